"""experiments.stop_signals (a signal becomes Interrupted, not inside a deferred block, handlers restored) and
experiments.manifest (the first difference named as a dotted path, values quoted short, path flags hashed);
pipeline.phases lets KeyboardInterrupt through."""
import argparse
import os
import signal
from pathlib import Path

import pytest

from rovi_system.experiments import manifest
from rovi_system.experiments.stop_signals import Interrupted, StopSignals
from rovi_system.pipeline.phases import PhaseClock


def test_sigterm_becomes_interrupted_and_handlers_come_back():
    previous = signal.getsignal(signal.SIGTERM)
    with StopSignals("t") as stop:
        with pytest.raises(Interrupted) as caught:
            os.kill(os.getpid(), signal.SIGTERM)
        assert isinstance(caught.value, KeyboardInterrupt) and caught.value.signum == signal.SIGTERM
        assert stop.signal_name == "SIGTERM"
    assert signal.getsignal(signal.SIGTERM) is previous


def test_a_signal_inside_a_deferred_block_is_raised_as_it_ends():
    done = []
    with StopSignals("t") as stop:
        with pytest.raises(Interrupted):
            with stop.deferred():
                os.kill(os.getpid(), signal.SIGINT)
                done.append("rows written")          # not cut by the signal
        assert done == ["rows written"]


def test_keyboard_interrupt_is_not_a_phase_failure():
    clock = PhaseClock(0, lambda: 0.0)
    with pytest.raises(KeyboardInterrupt):
        with clock.phase("reset"):
            raise KeyboardInterrupt
    with pytest.raises(SystemExit):
        with clock.phase("reset"):
            raise SystemExit(3)
    assert clock.records == []                       # neither recorded as a failed phase


def test_first_difference_is_a_dotted_path():
    recorded = {"a": 1, "b": {"c": [1, 2, {"d": "x"}]}}
    assert manifest.first_difference(recorded, recorded) is None
    assert manifest.first_difference(recorded, {"a": 1, "b": {"c": [1, 2, {"d": "y"}]}}) == ("b.c[2].d", "x", "y")
    assert manifest.first_difference(recorded, {"a": 1, "b": {"c": [1]}}) == ("b.c", [1, 2, {"d": "x"}], [1])
    assert manifest.first_difference({"a": 1}, {"a": 1, "e": 2}) == ("e", "<absent>", 2)


def test_check_names_the_first_compared_field_and_quotes_short(tmp_path):
    keys = [{"trial": 0}]
    old = manifest.build("x", 1, {"name": "n" * 500}, {"quick": False}, keys, ["trial"])
    new = manifest.build("x", 1, {"name": "m" * 500}, {"quick": True}, keys, ["trial"])
    with pytest.raises(manifest.ManifestMismatch) as caught:
        manifest.check(old, new, tmp_path)
    assert caught.value.field == "flags.quick"                     # flags come before config
    assert str(caught.value) == f"cannot resume {tmp_path}: field 'flags.quick' is false in campaign.json but true now"
    found = manifest.differences(old, manifest.build("x", 1, {"name": "m" * 500}, {"quick": False}, keys, ["trial"]))
    assert found[0][0] == "config.name" and len(manifest.describe(found[0])) < 400     # long values cut short
    manifest.check(old, manifest.build("x", 1, {"name": "n" * 500}, {"quick": False}, keys, ["trial"]), tmp_path)


def test_path_flags_are_their_files_hash(tmp_path):
    path = tmp_path / "profile.yaml"
    path.write_text("a: 1\n")
    args = argparse.Namespace(out=tmp_path, profile=path, other=None, seed=3, quiet=True)
    flags = manifest.flag_values(args)
    assert flags == {"profile": {"sha256": manifest.sha256_file(path)}, "other": None}
    assert manifest.flag_values(argparse.Namespace(profile=Path(tmp_path / "absent")))["profile"] == {
        "missing": str(tmp_path / "absent")}


def test_read_refuses_what_is_not_a_manifest(tmp_path):
    bad = tmp_path / "campaign.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="not a readable campaign manifest"):
        manifest.read(bad)
    bad.write_text("[1, 2]")
    with pytest.raises(ValueError, match="not a campaign manifest"):
        manifest.read(bad)
