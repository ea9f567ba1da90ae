"""What ``import parachute_env`` sets in numba: 512-bit vectors on AVX-512 CPUs, unless the
user chose the CPU features."""

import os
import subprocess
import sys

import llvmlite.binding as llvm
import numba
import pytest

import parachute_env  # noqa: F401


@pytest.mark.skipif("NUMBA_CPU_FEATURES" in os.environ or "NUMBA_CPU_NAME" in os.environ,
                    reason="the user chose the CPU features")
def test_wide_vectors_on_avx512_only():
    if llvm.get_host_cpu_features().get("avx512f"):
        assert numba.config.CPU_FEATURES.endswith(",-prefer-256-bit")
    else:
        assert numba.config.CPU_FEATURES is None


def test_the_users_cpu_features_win():
    env = dict(os.environ, NUMBA_CPU_FEATURES="+sse2")
    out = subprocess.run([sys.executable, "-c", "import parachute_env, numba; "
                          "print(numba.config.CPU_FEATURES)"], env=env, capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip() == "+sse2"
