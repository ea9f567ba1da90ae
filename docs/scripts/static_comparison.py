"""Static equilibrium of the paper's two cases: deformed rod (Eqs. 1-9) vs rigid rod (Eq. 10).

Run:  python docs/scripts/static_comparison.py
"""

import math

from parachute_env.params import paper_params
from parachute_env.physics.static import equilibrium, rigid_equilibrium

print("| case | model | theta (deg) | h (m) | T (N) | cargo depth (m) | tip (x, y) (m) |")
print("|---|---|---|---|---|---|---|")
for sim in (1, 2):
    p = paper_params(sim)
    r = rigid_equilibrium(p)
    e = equilibrium(p)
    tip = e.shape.half1[-1]
    label = f"{sim} ({p.cargo_mass:.0f} kg)"
    print(f"| {label} | rigid, Eq. (10) | {math.degrees(r.theta):.3f} | {r.cord_length:.3f} | "
          f"{r.tension:.1f} | {-r.cargo_position[1]:.3f} | ({p.half_length:.3f}, 0) |")
    print(f"| {label} | deformed rod | {math.degrees(e.theta):.3f} | {e.cord_length:.3f} | "
          f"{e.tension:.1f} | {-e.cargo_position[1]:.3f} | ({tip[0]:.3f}, {tip[1]:.3f}) |")
