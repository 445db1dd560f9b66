"""Shared fixtures: FMUs are built once (cached by their content GUID) into fmus/build."""

from __future__ import annotations

import pytest

from fmus.build import build_fmu
from support import vendor_build


@pytest.fixture(scope="session")
def fmu_path():
    """``fmu_path("motion")`` -> path of the built FMU (built on first use, then cached)."""
    cache: dict[str, str] = {}

    def get(name) -> str:
        key = name if isinstance(name, str) else name.name
        if key not in cache:
            cache[key] = str(build_fmu(name))
        return cache[key]

    return get


@pytest.fixture(scope="session")
def vendor(tmp_path_factory):
    """name -> path of each hand-written vendor FMU of tests/fmu/third_party (``VENDOR_FMUS``)."""
    out = tmp_path_factory.mktemp("vendor_fmus")
    return {name: str(vendor_build.build_vendor_fmu(name, out)) for name in vendor_build.VENDOR_FMUS}
