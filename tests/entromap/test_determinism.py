"""entromap keeps NumPy to its x86-64-v3 kernels, so a seed gives the same mission on AVX-512 machines too."""
import os
import subprocess
import sys

from entromap.determinism import NUMPY_KERNELS_ABOVE_X86_64_V3

PROBE = ("import {first}, numpy._core._multiarray_umath as m; "
         "print(m.__cpu_features__.get('X86_V4'), m.__cpu_features__.get('X86_V3'))")


def _probe(first: str, env=None) -> str:
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"} if env is None else env
    out = subprocess.run([sys.executable, "-c", PROBE.format(first=first)], env=env, capture_output=True,
                         text=True, check=True)
    return out.stdout.split()


def test_importing_entromap_or_labsim_first_keeps_numpy_off_its_avx512_kernels():
    for first in ("entromap", "labsim"):
        v4, _ = _probe(first)
        assert v4 == "False", first


def test_the_users_own_choice_of_kernels_is_kept():
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    env["NPY_DISABLE_CPU_FEATURES"] = "X86_V3 " + NUMPY_KERNELS_ABOVE_X86_64_V3
    _, v3 = _probe("entromap", env)
    assert v3 == "False"


def test_numpy_imported_first_is_too_late_and_says_so():
    out = subprocess.run([sys.executable, "-c", "import numpy, sys; from entromap.determinism import "
                          "cap_numpy_kernels; print(cap_numpy_kernels())"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_switch_is_passed_on_as_an_environment(monkeypatch):
    from entromap.determinism import numpy_kernel_env
    monkeypatch.setenv("NPY_DISABLE_CPU_FEATURES", "X86_V4")
    assert numpy_kernel_env() == {"NPY_DISABLE_CPU_FEATURES": "X86_V4"}
    monkeypatch.delenv("NPY_DISABLE_CPU_FEATURES")
    assert numpy_kernel_env() == {}


def _import_after_numpy(env=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-W", "always", "-c", "import numpy\nimport entromap"], env=env,
                          capture_output=True, text=True, check=True)


def test_a_program_that_imports_numpy_first_is_warned_its_missions_will_differ():
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    v4, _ = _probe("numpy", env)
    err = _import_after_numpy(env).stderr
    if v4 == "True":                     # this CPU has kernels above x86-64-v3, so NumPy chose them
        assert "RuntimeWarning" in err and "Import entromap" in err and "X86_V4" in err
    else:
        assert "RuntimeWarning" not in err


def test_no_warning_when_the_kernels_were_capped_by_the_environment():
    env = {**os.environ, "NPY_DISABLE_CPU_FEATURES": NUMPY_KERNELS_ABOVE_X86_64_V3}
    assert "RuntimeWarning" not in _import_after_numpy(env).stderr


def test_the_kernels_a_process_runs_are_named():
    from entromap.determinism import numpy_kernels
    assert numpy_kernels() == ""          # this test process imported entromap first (conftest)
