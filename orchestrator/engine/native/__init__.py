"""The master's native library, compiled with gcc on first use: the inner loop (master_loop.c)
and the FMI 2 logger callback that formats messages with vsnprintf (fmi2_logger.c).

The library is cached under fmus/build/_native by the hash of its sources, so a fresh clone
builds it once (``cranewear build`` does it up front) and parallel processes never see a
half-written file.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import subprocess
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCES = (HERE / "master_loop.c", HERE / "fmi2_logger.c")
_LIB: ctypes.CDLL | None = None


class MlInst(ctypes.Structure):
    _fields_ = [("comp", ctypes.c_void_p), ("do_step", ctypes.c_void_p), ("first_pair", ctypes.c_int), ("n_pairs", ctypes.c_int),
                ("fmi3", ctypes.c_int)]


class MlPair(ctypes.Structure):
    _fields_ = [
        ("src", ctypes.c_void_p), ("get", ctypes.c_void_p), ("dst", ctypes.c_void_p), ("set", ctypes.c_void_p),
        ("src_vr", ctypes.c_void_p), ("dst_vr", ctypes.c_void_p), ("buf", ctypes.c_void_p),
        ("n", ctypes.c_int), ("src_inst", ctypes.c_int), ("dst_inst", ctypes.c_int),
        ("src_fmi3", ctypes.c_int), ("dst_fmi3", ctypes.c_int), ("kind", ctypes.c_int),
    ]


#: the sink of fmi2_logger.c: (owner, instance name, status, category, formatted text)
LogSink = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)


class LogEnv(ctypes.Structure):
    """The componentEnvironment of one FMI 2 instance: where ml_fmi2_logger sends its text."""

    _fields_ = [("sink", LogSink), ("owner", ctypes.c_void_p)]


class MlRec(ctypes.Structure):
    _fields_ = [("comp", ctypes.c_void_p), ("get", ctypes.c_void_p), ("vr", ctypes.c_void_p), ("buf", ctypes.c_void_p),
                ("n", ctypes.c_int), ("inst", ctypes.c_int), ("fmi3", ctypes.c_int)]


def library_path() -> Path:
    from fmus.build import DEFAULT_OUT

    digest = hashlib.sha256(b"".join(s.read_bytes() for s in SOURCES)).hexdigest()[:12]
    return DEFAULT_OUT / "_native" / f"libcwmaster-{digest}.so"


def build() -> Path:
    path = library_path()
    if path.exists():
        return path
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=path.parent)
    os.close(fd)
    cmd = ["gcc", "-std=gnu99", "-O2", "-fPIC", "-shared", "-Wall", *map(str, SOURCES), "-o", tmp, "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        os.unlink(tmp)
        raise RuntimeError(f"compiling the master loop failed:\n{proc.stderr}")
    os.replace(tmp, path)
    return path


def library() -> ctypes.CDLL:
    global _LIB
    if _LIB is None:
        lib = ctypes.CDLL(str(build()))
        P = ctypes.POINTER
        lib.ml_run.restype = ctypes.c_int
        lib.ml_run.argtypes = [
            P(MlInst), ctypes.c_int, P(MlPair), P(MlRec), ctypes.c_int, P(ctypes.c_double), ctypes.c_int,
            ctypes.c_double, ctypes.c_double, ctypes.c_long, ctypes.c_long, ctypes.c_long, ctypes.c_int,
            P(ctypes.c_double), ctypes.c_long, P(ctypes.c_long), P(ctypes.c_long), P(ctypes.c_int), P(ctypes.c_int), P(ctypes.c_int),
            P(ctypes.c_double), ctypes.c_long, ctypes.c_double, P(ctypes.c_double),
        ]
        _LIB = lib
    return _LIB
