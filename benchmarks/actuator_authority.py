"""What the riser actuators can do to the canopy's pitch in the default (vortex) mode.

Run:  NUMBA_NUM_THREADS=1 python benchmarks/actuator_authority.py [--seeds 0 1 2 3]
          [--periods 4 8 12 16 24] [--seconds 120] [--scenarios paper2 random] [--json FILE]

Three measurements, each on the env's default plant (``ParachuteDescentEnv`` with its
defaults: vortex mode, fast fidelity, 0.1 s control step, stroke +-10 % of h0 = +-4 m, rate
1 m/s), over ``--seconds`` long episodes:

1. **Trim authority.** The differential command held at its limit (a = (+1, -1): cord 1
   lengthened by 4 m, cord 2 shortened by 4 m): the mean pitch and swing over the second half
   of the episode against the risers held (passive).
2. **Frequency response.** A differential sine a = (+A, -A) sin(2 pi t / T) at full
   amplitude (A = 1) for each period T; the rate limit turns it into a triangle wave of
   half-height min(4 m, rate T / 4). The response of the pitch at that frequency is the
   complex amplitude (lock-in over the whole periods of the episode's second half), averaged
   over the seeds: the coherent part survives the average, the vortex-driven oscillation
   (random phase from seed to seed) falls as 1/sqrt(seeds). The same lock-in of the
   passive runs gives that noise floor. Printed: the rest length's amplitude (m), the
   pitch's coherent amplitude (deg), the gain (deg per m of differential length) and the
   passive floor.
3. **Saturation of the baselines.** For the shipped PPO policy and the tuned PD (if they
   load), the fraction of control steps at the rate limit and at the stroke's end.

The passive pitch oscillation (its RMS) set against the gain at its period says how much of
it the actuators could cancel; docs/control.md (issue 17) quotes the output.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from parachute_env.envs import ParachuteDescentEnv


def run(scenario, seed, seconds, command):
    """One episode with ``command(t, obs) -> action``; traces of time, pitch, swing (rad),
    rest lengths (m)."""
    env = ParachuteDescentEnv(scenario=scenario, episode_seconds=seconds)
    obs, info = env.reset(seed=seed)
    t, pitch, swing, rest, failed = [], [], [], [], None
    while True:
        obs, _, terminated, truncated, info = env.step(command(info["time"], obs))
        t.append(info["time"])
        pitch.append(info["pitch"])
        swing.append(info["swing"])
        rest.append(info["rest_lengths"])
        if terminated or truncated:
            failed = info["failure"] if terminated else None
            break
    return {"time": np.array(t), "pitch": np.array(pitch), "swing": np.array(swing),
            "rest": np.array(rest), "failed": failed, "dt": env.control_dt,
            "stroke": env.actuator_stroke * env.sim.params.cord_rest_length,
            "rate": env.actuator_rate}


def lock_in(t, x, period, start):
    """Complex amplitude of x at the period over the whole periods after ``start``
    (x ~ Re(c exp(i w t)) -> c; for a sine command sin(w t), c = -i times its amplitude)."""
    w = 2.0 * math.pi / period
    n_periods = math.floor((t[-1] - start) / period)
    if n_periods < 1:
        return complex("nan")
    sel = (t > t[-1] - n_periods * period)
    ts, xs = t[sel], x[sel] - x[sel].mean()
    return complex(2.0 * np.mean(xs * np.exp(-1j * w * ts)))


def trim(args):
    rows = []
    for scenario in args.scenarios:
        for label, action in (("passive", (0.0, 0.0)), ("held +1/-1", (1.0, -1.0))):
            pitch, swing, fails = [], [], 0
            for seed in args.seeds:
                r = run(scenario, seed, args.seconds, lambda t, o, a=action: np.array(a))
                late = r["time"] > 0.5 * args.seconds
                pitch.append(np.degrees(r["pitch"][late].mean()))
                swing.append(np.degrees(r["swing"][late].mean()))
                fails += r["failed"] is not None
            rows.append({"scenario": scenario, "command": label,
                         "mean_pitch_deg": float(np.mean(pitch)),
                         "pitch_seed_sd_deg": float(np.std(pitch)),
                         "mean_swing_deg": float(np.mean(swing)), "failures": fails})
            print(f"{scenario:7s} {label:11s} mean pitch {np.mean(pitch):6.2f} deg "
                  f"(seed sd {np.std(pitch):.2f})  mean swing {np.mean(swing):6.2f} deg  "
                  f"failed {fails}", flush=True)
    return rows


def response(args):
    rows = []
    for scenario in args.scenarios:
        passive = [run(scenario, s, args.seconds, lambda t, o: np.zeros(2)) for s in args.seeds]
        rms = float(np.degrees(np.sqrt(np.mean(np.concatenate(
            [r["pitch"][r["time"] > 0.5 * args.seconds] ** 2 for r in passive])))))
        print(f"{scenario}: passive RMS pitch over the second half {rms:.2f} deg", flush=True)
        for period in args.periods:
            w = 2.0 * math.pi / period

            def sine(t, o, w=w):
                a = math.sin(w * t)
                return np.array([a, -a])

            forced = [run(scenario, s, args.seconds, sine) for s in args.seeds]
            start = 0.5 * args.seconds
            pitch_c = [lock_in(r["time"], r["pitch"], period, start) for r in forced]
            rest_c = [lock_in(r["time"], r["rest"][:, 0] - r["rest"][:, 1], period, start)
                      for r in forced]
            floor_c = [lock_in(r["time"], r["pitch"], period, start) for r in passive]
            coherent = abs(np.mean(pitch_c))
            floor = abs(np.mean(floor_c))
            # the incoherent part's expected size in the mean over the seeds
            noise = float(np.sqrt(np.mean(np.abs(floor_c) ** 2) / len(floor_c)))
            diff_amp = abs(np.mean(rest_c))
            row = {"scenario": scenario, "period_s": period,
                   "differential_amplitude_m": float(diff_amp),
                   "pitch_coherent_deg": float(np.degrees(coherent)),
                   "gain_deg_per_m": float(np.degrees(coherent) / diff_amp),
                   "passive_same_frequency_deg": float(np.degrees(floor)),
                   "incoherent_noise_deg": float(np.degrees(noise)),
                   "passive_rms_pitch_deg": rms,
                   "failures": int(sum(r["failed"] is not None for r in forced))}
            rows.append(row)
            print(f"  T {period:5.1f} s: differential {diff_amp:5.2f} m, pitch "
                  f"{row['pitch_coherent_deg']:5.2f} deg coherent (passive mean "
                  f"{row['passive_same_frequency_deg']:.2f}, "
                  f"noise {row['incoherent_noise_deg']:.2f}),"
                  f" gain {row['gain_deg_per_m']:.2f} deg/m, failed {row['failures']}",
                  flush=True)
    return rows


def saturation(args):
    rows = []
    try:
        from agents.controllers import pd_for
        from agents.ppo import PPOPolicy

        policies = {"PD": pd_for(), "PPO": PPOPolicy(os.path.join(
            os.path.dirname(__file__), "..", "agents", "pretrained", "ppo_parachute"))}
    except Exception as exc:  # the agents' extras may be missing
        print(f"saturation: baselines not loaded ({exc})")
        return rows
    for name, policy in policies.items():
        for scenario in args.scenarios:
            at_rate, at_end, steps = 0, 0, 0
            for seed in args.seeds:
                r = run(scenario, seed, 30.0,
                        lambda t, o, p=policy: p.predict(o, deterministic=True)[0])
                rest = np.vstack([np.full(2, 40.0), r["rest"]])
                step = np.abs(np.diff(rest, axis=0))
                limit = r["rate"] * r["dt"]
                at_rate += int(np.sum(step >= limit * (1 - 1e-9)))
                at_end += int(np.sum(np.abs(r["rest"] - 40.0) >= r["stroke"] * (1 - 1e-9)))
                steps += step.size
            rows.append({"controller": name, "scenario": scenario,
                         "at_rate_limit": at_rate / steps, "at_stroke_end": at_end / steps})
            print(f"{name:4s} {scenario:7s}: at the rate limit {at_rate / steps:5.1%} of "
                  f"actuator-steps, at the stroke's end {at_end / steps:5.1%}", flush=True)
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3])
    parser.add_argument("--periods", type=float, nargs="+", default=[4, 8, 12, 16, 24])
    parser.add_argument("--seconds", type=float, default=120.0)
    parser.add_argument("--scenarios", nargs="+", default=["paper2", "random"])
    parser.add_argument("--only", choices=("trim", "response", "saturation"), default=None)
    parser.add_argument("--json", default=None, help="write the figures to this file")
    args = parser.parse_args()
    out = {}
    for name, fn in (("trim", trim), ("response", response), ("saturation", saturation)):
        if args.only in (None, name):
            print(f"== {name}", flush=True)
            out[name] = fn(args)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
