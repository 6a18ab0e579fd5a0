"""Output folders written atomically (powderbreak._files): a Ctrl-C at any moment leaves the
previous folder or the complete new one, the command line says which, and a command's record
of what it wrote is its own."""

from pathlib import Path

import numpy as np
import pytest


@pytest.mark.parametrize("with_exchange", [True, False], ids=["exchange", "two_renames"])
def test_ctrl_c_in_the_clean_up_says_the_new_report_is_written(tmp_path, monkeypatch,
                                                              with_exchange):
    """A Ctrl-C after the new folder has replaced the old one (while the previous report is
    removed) is InterruptedAfterWriting, a KeyboardInterrupt naming the target, and the
    command line says the new report is complete (it said the previous one was left); a
    Ctrl-C before the replacement stays a plain KeyboardInterrupt and leaves the previous."""
    from powderbreak.cli import _interrupted
    from powderbreak.errors import InterruptedAfterWriting
    from powderbreak import _files
    target = tmp_path / "out"

    def write(text):
        with _files.atomic_directory(target) as tmp:
            (tmp / "summary.json").write_text(text)
    write("previous")
    if not with_exchange:
        monkeypatch.setattr(_files, "exchange", lambda a, b: False)
    real = _files.shutil.rmtree

    def interrupted(path, *a, **k):           # Ctrl-C while the set-aside folder goes
        real(path, *a, **k)
        if Path(path).name.startswith((".out.tmp-", ".out.old-")):
            raise KeyboardInterrupt
    monkeypatch.setattr(_files.shutil, "rmtree", interrupted)
    with pytest.raises(KeyboardInterrupt) as info:     # (a bare one would stop pytest)
        write("new")
    assert isinstance(info.value, InterruptedAfterWriting), repr(info.value)
    assert info.value.target == str(target)
    assert (target / "summary.json").read_text() == "new"
    assert _interrupted([], info.value) == 130

    def before_replacing(path):                # the report's own files, then Ctrl-C
        raise KeyboardInterrupt
    monkeypatch.setattr(_files.shutil, "rmtree", real)
    with pytest.raises(KeyboardInterrupt) as info:
        with _files.atomic_directory(target) as tmp:
            (tmp / "summary.json").write_text("newer")
            before_replacing(tmp)
    assert not isinstance(info.value, InterruptedAfterWriting)
    assert (target / "summary.json").read_text() == "new"


def test_the_interrupt_messages(capsys, tmp_path):
    """Before any report of the command is in place, the previous one is left; after it (the
    exception says so, or the command's record of its writes does: a Ctrl-C while the
    summary prints), the new one is complete. The record is the command's own: a write
    outside its block, or in an earlier block, is not in it."""
    from powderbreak.cli import _interrupted
    from powderbreak.errors import InterruptedAfterWriting
    from powderbreak import _files
    with _files.atomic_directory(tmp_path / "before") as tmp:     # no command: not recorded
        (tmp / "summary.json").write_text("{}")
    with _files.recording_writes() as earlier:
        with _files.atomic_directory(tmp_path / "earlier") as tmp:
            (tmp / "summary.json").write_text("{}")
    assert earlier == [str(tmp_path / "earlier")]
    with _files.recording_writes() as written:
        assert _interrupted(written, KeyboardInterrupt()) == 130
        assert "previous report is left as it was" in capsys.readouterr().err
        assert _interrupted(written, InterruptedAfterWriting("reports/x")) == 130
        err = capsys.readouterr().err
        assert "reports/x holds the new report, complete" in err and "previous" not in err
        with _files.atomic_directory(tmp_path / "out") as tmp:
            (tmp / "summary.json").write_text("{}")
        assert written == [str(tmp_path / "out")]
        assert _interrupted(written, KeyboardInterrupt()) == 130
        assert f"{tmp_path / 'out'} holds the new report, complete" in capsys.readouterr().err


def test_a_ctrl_c_inside_the_replacement_is_raised_after_it():
    """The replacement and its record are one step: a SIGINT that arrives inside is raised
    as the block ends, with numpy's threads running (a signal mask lets them take it, and
    Python raised it inside the block at the next release of the lock: the sleep here)."""
    import os
    import signal
    import time
    from powderbreak._files import _interrupts_deferred
    np.ones((300, 300)) @ np.ones((300, 300))          # BLAS threads started
    inside = []
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            with _interrupts_deferred():
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.05)
                inside.append("finished")
    finally:
        signal.signal(signal.SIGINT, before)
    assert inside == ["finished"]
