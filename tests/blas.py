"""Code run under several of OpenBLAS's kernels, for checks that a result does not depend
on the kernel OpenBLAS selects for the CPU."""

import os
import platform
import subprocess
import sys

import pytest

KERNELS = ("Sandybridge", "Haswell")
"""Two kernels whose products round differently in the last bits on x86-64."""

x86_only = pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"),
                              reason="OpenBLAS's kernels are chosen by name on x86-64 only")


def outputs_under_kernels(code: str) -> set[str]:
    """What `code` prints under each kernel of `KERNELS` the CPU can run."""
    outputs = set()
    for kernel in KERNELS:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env={**os.environ, "OPENBLAS_CORETYPE": kernel})
        if out.returncode < 0:  # the CPU lacks the kernel's instructions
            continue
        assert out.returncode == 0, out.stderr
        outputs.add(out.stdout)
    assert outputs, "no kernel ran"
    return outputs
