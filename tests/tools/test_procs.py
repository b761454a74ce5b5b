"""Child processes: started without preexec_fn (unsafe once the launcher has threads),
and their group is signalled only while the child's pid is still held (unreaped), so a
group id reused by another process after the reap is never hit."""

import os
import subprocess
import sys
import time

from fcswarm import procs


def _state(pid):
    """The /proc state letter of pid ('Z' for a zombie), None once it is reaped."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return None


def test_no_preexec_fn_and_the_nice_value_is_applied(tmp_path, monkeypatch):
    seen = {}
    real = subprocess.Popen

    def spy(*a, **kw):
        seen.update(kw)
        return real(*a, **kw)

    monkeypatch.setattr(subprocess, "Popen", spy)
    c = procs.Child("sleeper", ["sleep", "5"], tmp_path / "s.log", nice=3).start()
    try:
        assert seen.get("preexec_fn") is None
        assert seen.get("process_group") == 0 or seen.get("start_new_session")
        deadline = time.monotonic() + 5
        while os.getpriority(os.PRIO_PROCESS, c.pid) != os.getpriority(os.PRIO_PROCESS, 0) + 3:
            assert time.monotonic() < deadline, "nice value never applied"
            time.sleep(0.01)
        assert os.getpgid(c.pid) == c.pid  # its own process group
    finally:
        c.signal(9)
        c.wait(5)
        c.close()


def test_the_group_is_killed_before_the_reap_never_after(tmp_path, monkeypatch):
    calls = []
    real = os.killpg

    def spy(pgid, sig):
        calls.append((pgid, sig, _state(pgid)))
        return real(pgid, sig)

    monkeypatch.setattr(os, "killpg", spy)
    for end in ("wait", "poll"):
        c = procs.Child("quick", [sys.executable, "-c", "pass"], tmp_path / f"{end}.log").start()
        if end == "wait":
            assert c.wait(10) == 0
        else:
            deadline = time.monotonic() + 10
            while c.poll() is None:
                assert time.monotonic() < deadline
                time.sleep(0.01)
        c.close()
        mine = [x for x in calls if x[0] == c.pid]
        assert mine, "the group of the ended child was not cleared"
        assert all(state == "Z" for _, _, state in mine), mine  # still held: not reusable
        assert _state(c.pid) is None  # and reaped afterwards
