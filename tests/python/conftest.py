"""What the tests of the FMU pair share: the examples on the import path
and the packaged FMUs (`cargo run --profile tool -p fmu -- build` writes
them to target/fmu/, or the paths in TRANSDUCER_FMU and MPSCRACK_FMU)."""

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples" / "python"))

TRANSDUCER = Path(os.environ.get("TRANSDUCER_FMU", ROOT / "target" / "fmu" / "Transducer.fmu"))
MPSCRACK = Path(os.environ.get("MPSCRACK_FMU", ROOT / "target" / "fmu" / "MpsCrack.fmu"))


@pytest.fixture(scope="module")
def fmus():
    """(Transducer.fmu, MpsCrack.fmu) as paths; fails when one is missing."""
    for f in (TRANSDUCER, MPSCRACK):
        if not f.exists():
            pytest.fail(f"{f} is missing: run `cargo run --profile tool -p fmu -- build` first")
    return str(TRANSDUCER), str(MPSCRACK)
