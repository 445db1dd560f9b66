"""The hand-written vendor FMUs (tests/fmu/third_party), built once per test session."""

from __future__ import annotations

import pytest

from support import vendor_build


@pytest.fixture(scope="session")
def vendor(tmp_path_factory):
    """name -> path of each vendor FMU of ``VENDOR_FMUS``."""
    out = tmp_path_factory.mktemp("vendor_fmus")
    return {name: str(vendor_build.build_vendor_fmu(name, out)) for name in vendor_build.VENDOR_FMUS}
