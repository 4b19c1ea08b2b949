"""The linearisation cache (jsbsim_bridge.linearise.cached, issue 36): an entry carries its own key and
a checksum of its numbers and is used only when both agree; anything else (a FIFO, which a plain read
blocks on forever, /dev/zero, read until the memory is gone, the entry of another configuration copied
under this one's name, one edited digit, ...) is a miss said in one warning line, computed again and
replaced, never used. The key check needs no JSBSim run; the last test flies the 737 (marked jsbsim)."""

from __future__ import annotations

import json
import os

import pytest

from ailc.plants.facts import ModelParams
from jsbsim_bridge import linearise as lin

KEY, OTHER = "a" * 64, "b" * 64
TRUE = ModelParams(
    Lbar_a=1.1, Lbar_0=0.2, M_alpha=-3.3, M_q=-1.4, M_delta=-5.123456789, M_0=0.0, VT=230.0, g=9.8
)
FOREIGN = ModelParams(Lbar_a=0.9, Lbar_0=0.3, M_alpha=-2.0, M_q=-1.0, M_delta=-4.0, M_0=0.0, VT=210.0, g=9.8)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(lin.CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(lin, "_MEMORY", {})
    folder = tmp_path / "linearisation"
    folder.mkdir()
    return folder


def _fifo(p):
    os.mkfifo(p)


def _edit(change):
    def write(p):
        p.write_text(json.dumps(change(lin.entry(KEY, TRUE))))

    return write


def _one_digit(d):
    d["params"]["M_delta"] = -5.123456788
    return d


BAD = {  # the four, then new cases of the class
    "a FIFO": _fifo,
    "/dev/zero": lambda p: p.symlink_to("/dev/zero"),
    "another configuration's entry": lambda p: p.write_text(json.dumps(lin.entry(OTHER, FOREIGN))),
    "one digit of M_delta changed": _edit(_one_digit),
    # new
    "an entry of the older format (numbers only)": lambda p: p.write_text(json.dumps(FOREIGN.as_dict())),
    "a checksum recomputed without the key": _edit(lambda d: {**d, "key": OTHER}),
    "binary garbage": lambda p: p.write_bytes(b"\x00\xff" * 100),
    "larger than any entry": lambda p: p.write_text(" " * (1 << 17) + "{}"),
    "a NaN": _edit(lambda d: {**d, "params": {**d["params"], "M_q": float("nan")}}),
    "a folder": lambda p: p.mkdir(),
}


@pytest.mark.parametrize("case", list(BAD))
def test_a_foreign_or_damaged_entry_is_a_miss_in_one_warning_line(case, cache, capsys):
    path = cache / f"{KEY}.json"
    BAD[case](path)
    computed = []
    got = lin.cached(KEY, lambda: computed.append(1) or TRUE)
    assert got == TRUE and computed == [1]  # computed again, never the entry's numbers
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("warning: linearisation cache: ") and str(path) in err
    if case != "a folder":  # (replaced by the entry computed; a folder cannot be)
        assert lin.check_entry(json.loads(path.read_text()), KEY) == TRUE


def test_an_entry_of_its_own_key_is_used_and_says_nothing(cache, capsys):
    (cache / f"{KEY}.json").write_text(json.dumps(lin.entry(KEY, TRUE)))
    assert lin.cached(KEY, lambda: pytest.fail("computed although the entry is good")) == TRUE
    assert capsys.readouterr().err == ""


def test_an_entry_written_is_read_back_exactly(cache):
    assert lin.cached(KEY, lambda: TRUE) == TRUE
    lin._MEMORY.clear()
    assert lin.cached(KEY, lambda: pytest.fail("computed again")) == TRUE


@pytest.mark.jsbsim
def test_the_737_with_the_a320s_entry_under_its_digest_flies_with_its_own(tmp_path, monkeypatch, capsys):
    from jsbsim_bridge.plant import JSBSimPlant

    monkeypatch.setenv(lin.CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(lin, "_MEMORY", {})
    plants = {
        a: JSBSimPlant.from_config({"aircraft": a}, dt=1 / 120, run_dir=None, source="s")
        for a in ("737", "A320")
    }
    try:
        own = {a: p.linearise() for a, p in plants.items()}
        folder = tmp_path / "linearisation"
        key737, key320 = (plants[a]._linearisation_key() for a in ("737", "A320"))
        (folder / f"{key737}.json").write_bytes((folder / f"{key320}.json").read_bytes())
        lin._MEMORY.clear()
        capsys.readouterr()
        assert plants["737"].linearise() == own["737"] != own["A320"]
        assert "another configuration" in capsys.readouterr().err
    finally:
        for p in plants.values():
            p.close()
