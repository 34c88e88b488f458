"""Shared fixtures: the real data folder (GEORAY_DATA) and a simulated demo corridor."""

import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def shared_data(name):
    """A folder of GEORAY_DATA (default ../shared/data beside the checkout); a test fails when
    GEORAY_DATA is set and the folder is missing, and skips only when the variable is unset and
    the default folder does not exist."""
    root = os.environ.get("GEORAY_DATA")
    base = pathlib.Path(root) if root else REPO.parent / "shared" / "data"
    folder = base / name
    if not folder.is_dir():
        if root:
            pytest.fail(f"GEORAY_DATA={root} is set but {folder} is missing")
        pytest.skip(f"{folder} missing and GEORAY_DATA unset")
    return folder


CORRIDOR_LENGTH_M = 40.0


@pytest.fixture(scope="session")
def corridor(tmp_path_factory):
    """The demo corridor's scene (georay sim defaults) cut to 40 m, simulated once per session."""
    import georay

    out = tmp_path_factory.mktemp("corridor")
    summary = georay.simulate(out, length_m=CORRIDOR_LENGTH_M)
    return out, summary
