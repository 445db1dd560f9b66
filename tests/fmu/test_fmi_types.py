"""FMI 3 arrays and the non-Real types through the master, with the hand-written vendor FMUs
(tests/fmu/third_party): array connections, parameters and recording against the element-wise
recurrence, scalar-array mismatches and Binary parameters refused by the check, Integers beyond
2^53 recorded exactly, Booleans as bool, Binary and String connections carried and recorded
byte for byte (zero bytes, non-ASCII text), in memory and in Parquet."""

from __future__ import annotations

import numpy as np
import pyarrow.parquet as pq
import pytest

from orchestrator.engine.errors import ConfigError
from orchestrator.engine.master import Master, simulate
from orchestrator.engine.recorder import ParquetRecorder
from orchestrator.engine.system import load_system

H = 0.01
GAINS_F, GAINS_G = [2.0, -1.0, 0.5], [1.0, 2.0, 3.0]  # g keeps the FMU's start value 1 2 3
U_F = [1.0, 2.0, 3.0]


def _arrays(vendor, scheme="gauss-seidel", stop=0.05, record=("f.y_vec", "g.y_vec")):
    return {
        "instances": {"f": {"fmu": vendor["vendor_lag3"], "parameters": {"gains": GAINS_F, "u_vec": U_F}},
                      "g": {"fmu": vendor["vendor_lag3"]}},
        "connections": [{"src": "f.y_vec", "dst": "g.u_vec"}],
        "step": H, "stop": stop, "scheme": scheme, "record": {"signals": list(record)},
    }


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_an_array_connection_carries_every_element(vendor, scheme):
    """f.y_vec = gains_f u_f from the first step on; g sees it at once (Gauss-Seidel) or one
    step later (Jacobi) and multiplies by its own gains."""
    frame = simulate(_arrays(vendor, scheme)).frame()
    f_cols, g_cols = [f"f.y_vec[{k}]" for k in range(3)], [f"g.y_vec[{k}]" for k in range(3)]
    assert list(frame.columns) == ["time", *f_cols, *g_cols]
    f_y = np.multiply(GAINS_F, U_F)
    np.testing.assert_array_equal(frame[f_cols].to_numpy(), [np.zeros(3)] + [f_y] * 5)
    lag = 1 if scheme == "jacobi" else 0
    expected_g = [np.zeros(3)] * (1 + lag) + [np.multiply(GAINS_G, f_y)] * (5 - lag)
    np.testing.assert_array_equal(frame[g_cols].to_numpy(), expected_g)


def test_the_check_refuses_array_and_binary_mismatches(vendor):
    raw = _arrays(vendor)
    raw["instances"]["f"]["parameters"].update(gains=1.0, K=[1.0, 2.0], key="00ff", u_vec=[1.0, "x", 3.0])
    raw["instances"]["g"]["parameters"] = {"gains": [1.0, 2.0]}
    raw["connections"] += [{"src": "f.y", "dst": "g.u_vec"}, {"src": "f.y_vec", "dst": "g.u"}]
    raw["record"]["signals"] += ["f.blob"]
    with pytest.raises(ConfigError) as info:
        load_system(raw)
    assert sorted(info.value.problems) == sorted([
        "instances.f.parameters.gains: is an array of shape (3,), expects a list of 3 values, got 1.0",
        "instances.f.parameters.K: is a scalar, got a list [1.0, 2.0]",
        "instances.f.parameters.key: Binary parameters are not supported",
        "instances.g.parameters.gains: is an array of shape (3,), expects a list of 3 values, got [1.0, 2.0]",
        "instances.f.parameters.u_vec: expects Real, got list [1.0, 'x', 3.0]",
        "connections[1]: shape mismatch: f.y is a scalar, g.u_vec is an array of shape (3,)",
        "connections[1].dst: input g.u_vec is already connected by connections[0]",
        "connections[2]: shape mismatch: f.y_vec is an array of shape (3,), g.u is a scalar",
    ])


def _counters(vendor):
    return {"instances": {"f": {"fmu": vendor["vendor_lag3"], "parameters": {"offset": 2_000_000_000, "u": 1.0}}},
            "step": H, "stop": 0.05, "record": {"signals": ["f.big", "f.count", "f.rising", "f.y"]}}


def test_integers_beyond_a_double_are_recorded_exactly(vendor):
    frame = simulate(_counters(vendor)).frame()
    steps = np.arange(6, dtype=np.uint64)
    assert frame["f.big"].dtype == np.uint64 and frame["f.count"].dtype == np.int64 and frame["f.rising"].dtype == bool
    np.testing.assert_array_equal(frame["f.big"].to_numpy(), np.uint64(2 ** 64 - 1) - steps)
    np.testing.assert_array_equal(frame["f.count"].to_numpy(), 2_000_000_000 + np.arange(6))
    assert frame["f.rising"].tolist() == [False] + [True] * 5  # y rises towards K u = 1


def test_parquet_columns_keep_their_types(vendor, tmp_path):
    path = tmp_path / "counters.parquet"
    simulate(_counters(vendor), recorder=ParquetRecorder(path))
    table = pq.read_table(path)
    assert [str(t) for t in table.schema.types] == ["double", "uint64", "int64", "bool", "double"]
    assert table["f.big"].to_pylist() == [2 ** 64 - 1 - k for k in range(6)]
    assert table["f.rising"].to_pylist() == [False] + [True] * 5


def test_binary_outputs_are_read_as_bytes(vendor):
    raw = _counters(vendor)
    m = Master(raw)
    try:
        m.initialize()
        m.run(stop=0.03)
        assert m.get("f.blob") == b"step 3"
    finally:
        m.free()


#: f's Binary key: zero bytes, a byte that is no UTF-8, and the UTF-8 of "é"
KEY = b"\x00\xff\x00\xc3\xa9\x00"
#: f's String label_in: Latin, Greek, CJK and a character beyond the BMP
LABEL = "Rad 3, grüner Lauf: μ = 0.3, 車輪 🚧"


def _binary_pair(vendor, scheme):
    """f.blob ("step <n>" + key) into g.blob_in, f.label into g.label_in, FMI 3 to FMI 3."""
    return {"instances": {"f": {"fmu": vendor["vendor_lag3"], "parameters": {"label_in": LABEL}},
                          "g": {"fmu": vendor["vendor_lag3"]}},
            "connections": [{"src": "f.blob", "dst": "g.blob_in"}, {"src": "f.label", "dst": "g.label_in"}],
            "step": H, "stop": 0.04, "scheme": scheme, "record": {"signals": ["f.blob", "g.blob", "f.label", "g.label"]}}


def _expected_pair(scheme):
    """The rows the vendor FMU's definition gives (blob = "step <n>" + key + blob_in and label =
    label_in as sampled at the last doStep): g samples f's output of the same step (Gauss-Seidel)
    or of the step before (Jacobi); before its first step g has sampled nothing."""
    lag = 1 if scheme == "jacobi" else 0
    f_blob = [b"step %d" % k + KEY for k in range(5)]
    g_blob = [b"step 0"] + [b"step %d" % k + f_blob[k - lag] for k in range(1, 5)]
    f_label = [""] + [LABEL] * 4
    g_label = [""] * (1 + lag) + [LABEL] * (4 - lag)
    return f_blob, g_blob, f_label, g_label


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_binary_and_string_connections_between_fmi3_fmus_are_recorded_byte_for_byte(vendor, scheme):
    """Issue 18 item 3: Binary connections and String / Binary recording were refused."""
    f_blob, g_blob, f_label, g_label = _expected_pair(scheme)
    result = simulate(_binary_pair(vendor, scheme), parameters={"f": {"key": KEY}})
    frame = result.frame()
    assert list(frame.columns) == ["time", "f.blob", "g.blob", "f.label", "g.label"]
    assert frame["f.blob"].tolist() == f_blob
    assert frame["g.blob"].tolist() == g_blob
    assert frame["f.label"].tolist() == f_label
    assert frame["g.label"].tolist() == g_label
    assert np.isnan(result.data[:, 1:]).all()  # the float view has no value for text and bytes


def test_string_and_binary_columns_in_parquet(vendor, tmp_path):
    path = tmp_path / "pair.parquet"
    simulate(_binary_pair(vendor, "gauss-seidel"), recorder=ParquetRecorder(path), parameters={"f": {"key": KEY}})
    table = pq.read_table(path)
    assert [str(t) for t in table.schema.types] == ["double", "binary", "binary", "string", "string"]
    f_blob, g_blob, f_label, g_label = _expected_pair("gauss-seidel")
    assert table["f.blob"].to_pylist() == f_blob and table["g.blob"].to_pylist() == g_blob
    assert table["f.label"].to_pylist() == f_label and table["g.label"].to_pylist() == g_label
    assert table["g.blob"].to_pylist()[-1].count(0) == 3  # the key's zero bytes, none dropped or added
