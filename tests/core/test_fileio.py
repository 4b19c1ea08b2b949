"""The one file reader (ailc.core.fileio, issue 36): what is not a regular file is refused before it is
read (a FIFO would block the open, /dev/zero never ends), a size is capped where one is known, an NPZ
member's header is checked against the member's size before its array is allocated, and garbage is a
one-line error naming the file, never a traceback of the decoder."""

from __future__ import annotations

import io
import os
import zipfile

import numpy as np
import pytest

from ailc.core.errors import AILCError
from ailc.core.fileio import Damaged, read_json, read_npz, read_record, read_user_text, write_npz


def _fifo(p):
    os.mkfifo(p)


def _dev_zero(p):
    p.symlink_to("/dev/zero")


def _object_array(p):
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        member = io.BytesIO()
        np.lib.format.write_array(member, np.array([{"a": 1}], dtype=object), allow_pickle=True)
        zf.writestr("data.npy", member.getvalue())
    p.write_bytes(buf.getvalue())


def _huge_header(p):
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        member = io.BytesIO()
        np.lib.format.write_array_header_2_0(
            member, {"descr": "<f8", "fortran_order": False, "shape": (10**7, 10**6)}
        )
        zf.writestr("data.npy", member.getvalue())
    p.write_bytes(buf.getvalue())


def _truncated(p):
    write_npz(p, {"data": np.arange(1000.0)})
    p.write_bytes(p.read_bytes()[:700])


NOT_FILES = {
    "a FIFO": _fifo,
    "/dev/zero": _dev_zero,
    "a folder": lambda p: p.mkdir(),
    "missing": lambda p: None,
}
NPZ_GARBAGE = {
    "not a zip": lambda p: p.write_bytes(b"garbage" * 10),
    "empty": lambda p: p.write_bytes(b""),
    "truncated": _truncated,
    "a pickled object array": _object_array,
    "a header of 10^13 values": _huge_header,
    "a member that is not an array": lambda p: zipfile.ZipFile(p, "w").writestr("x.txt", "hi"),
}


@pytest.mark.parametrize("case", list(NOT_FILES))
@pytest.mark.parametrize("reader", ["npz", "json", "text"])
def test_what_is_not_a_regular_file_is_one_line_before_any_read(case, reader, tmp_path):
    p = tmp_path / "x"
    NOT_FILES[case](p)
    read = {"npz": read_npz, "json": lambda q: read_json(q, "record"), "text": read_user_text}[reader]
    with pytest.raises(AILCError) as err:
        read(p)
    assert "\n" not in str(err.value) and str(p) in str(err.value)


@pytest.mark.parametrize("case", list(NPZ_GARBAGE))
def test_a_damaged_npz_is_one_line_naming_it(case, tmp_path):
    p = tmp_path / "x.npz"
    NPZ_GARBAGE[case](p)
    with pytest.raises(Damaged) as err:
        read_npz(p)
    assert "\n" not in str(err.value) and str(err.value).startswith(f"{p}: damaged")


def test_an_npz_written_is_read_back_exactly_and_a_cap_is_kept(tmp_path):
    a = {"data": np.linspace(0, 1, 7).reshape(7, 1), "labels": np.array(["x"], dtype="U32"), "k": np.array(3)}
    write_npz(tmp_path / "x.npz", a)
    back = read_npz(tmp_path / "x.npz")
    assert sorted(back) == ["data", "k", "labels"] and all(np.array_equal(back[k], a[k]) for k in a)
    with pytest.raises(Damaged, match="larger than 100 bytes"):
        read_npz(tmp_path / "x.npz", most=100)


@pytest.mark.parametrize(
    "data,words",
    [
        (b"\xff\xfe{\x00}\x00", "not JSON"),  # UTF-16
        (b'{"a": 1', "not JSON"),
        (b"[1, 2]", "a list, not the mapping"),
        (b"null", "a null, not the mapping"),
        (b'{"tool": 5, "kind": "run"}', "tool is 5, not a string"),
    ],
)
def test_a_damaged_record_is_one_line(data, words, tmp_path):
    p = tmp_path / "r.json"
    p.write_bytes(data)
    with pytest.raises(Damaged, match=words) as err:
        read_record(p, "marker", {"tool": str, "kind": str}, "redo it")
    assert "\n" not in str(err.value) and str(err.value).endswith("; redo it")
