"""The packaged libraries load where users are: linked against glibc 2.17
(the manylinux2014 level: RHEL 7 and 8, Ubuntu 18.04 and 20.04 hosts).

`fmu build` links them with cargo-zigbuild against that baseline
(fmu/src/package.rs); this reads the symbol versions each library needs.
"""

import os
import re
import subprocess
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FMUS = Path(os.environ.get("MPSCRACK_FMU", ROOT / "target" / "fmu" / "MpsCrack.fmu")).parent
BASELINE = (2, 17)


def needed_glibc(lib: Path):
    """The glibc symbol versions the dynamic symbols of `lib` refer to."""
    out = subprocess.run(["objdump", "-T", str(lib)], check=True,
                         capture_output=True, text=True).stdout
    return sorted({tuple(int(p) for p in m.split("."))
                   for m in re.findall(r"GLIBC_(\d+(?:\.\d+)+)", out)})


@pytest.mark.parametrize("name", ["MpsCrack", "Transducer"])
def test_packaged_library_needs_at_most_glibc_2_17(name, tmp_path):
    """Goal: the library inside each .fmu needs no glibc symbol newer than
    2.17. Setup: binaries/linux64/<name>.so out of the archive, `objdump -T`.
    Reference: the highest GLIBC_x.y version it lists is at most 2.17, and
    it lists some (an empty list would mean the check read nothing)."""
    fmu = FMUS / f"{name}.fmu"
    if not fmu.exists():
        pytest.fail(f"{fmu} is missing: run `cargo run --profile tool -p fmu -- build` first")
    with zipfile.ZipFile(fmu) as z:
        z.extract(f"binaries/linux64/{name}.so", tmp_path)
    versions = needed_glibc(tmp_path / "binaries" / "linux64" / f"{name}.so")
    assert versions, "objdump -T listed no GLIBC symbol version"
    assert max(versions) <= BASELINE, (
        f"{name}.so needs glibc {'.'.join(map(str, max(versions)))}: "
        f"build it with cargo-zigbuild (pip install -r fmu/requirements-build.txt)")
