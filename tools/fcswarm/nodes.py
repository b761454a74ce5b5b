"""The node processes of a multi-process run: started, killed at a scripted crash,
started again at its restart, and restarted when one dies with [bus] on_timeout = "hold".
Every such event is recorded for launch.json (`events`)."""

import queue
import signal
import time

from .procs import Child, describe_exit

MAX_RESTARTS = 3  # unscheduled restarts of one UAV's process ([bus] on_timeout = "hold")


class NodeSupervisor:
    """The run's node children (nodes, changed in place on a restart) and their events.
    run is the runmulti.MultiRun that owns the children, the console and the manifest."""

    def __init__(self, run, node_args, sim_nice, on_timeout):
        self.run = run
        self.node_args, self.sim_nice, self.on_timeout = node_args, sim_nice, on_timeout
        self.nodes = []
        self.events = []                   # what happened to node processes, for launch.json
        self.plant_events = queue.Queue()  # event lines of the plant (its reader thread)

    def start(self, uav, generation=0):
        r = self.run
        suffix = f".{generation}" if generation else ""
        node = Child(f"node {uav}" + (f" (restart {generation})" if generation else ""),
                     r.in_netns([r.exe["node"], "--id", str(uav)] + self.node_args),
                     r.logs / f"node-{uav}{suffix}.log", nice=self.sim_nice, run_key=r.run_key)
        node.uav, node.generation = uav, generation
        return r.kids.start(node)

    def add(self, uav):
        node = self.start(uav)
        self.nodes.append(node)
        return node

    def _replace(self, old):
        new = self.start(old.uav, old.generation + 1)
        self.nodes[self.nodes.index(old)] = new
        return new

    def _event(self, what, uav, **kv):
        started = self.run.progress.started
        e = {"what": what, "uav": uav, "wall_s": round(time.monotonic() - started, 3), **kv}
        self.events.append(e)
        self.run.manifest["events"] = self.events
        return e

    def _crash(self, n, kv):
        n.expected_end = True
        n.signal(signal.SIGKILL)
        n.wait(5.0)
        self._event("crash", n.uav, step=int(kv.get("step", -1)), t=kv.get("t"), pid=n.pid,
                    action="SIGKILL")
        self.run.ui.info(f"UAV {n.uav}: crash at t = {kv.get('t')} s ([[network.crash]]): "
                         f"killed {n.name} (pid {n.pid})")

    def _restart(self, n, kv):
        new = self._replace(n)
        self._event("restart", n.uav, step=int(kv.get("step", -1)), t=kv.get("t"), pid=new.pid)
        self.run.ui.info(f"UAV {n.uav}: restart at t = {kv.get('t')} s: started {new.name} "
                         f"(pid {new.pid})")

    def handle_events(self):
        """The plant's `event crash|restart` lines ([[network.crash]]): SIGKILL the UAV's
        node process at the crash, start a new one at the restart (it joins through
        hello -> config -> ready, sitl/common/PROTOCOL.md)."""
        while True:
            try:
                kv = self.plant_events.get_nowait()
            except queue.Empty:
                return
            try:
                uav = int(kv.get("uav"))
            except (TypeError, ValueError):
                continue
            mine = [n for n in self.nodes if n.uav == uav]
            what = kv.get("what")
            if what == "crash" and mine:
                self._crash(mine[0], kv)
            elif what == "restart" and mine:
                self._restart(mine[0], kv)
            elif what == "rejoin":
                self._event("rejoin", uav, step=int(kv.get("step", -1)), t=kv.get("t"))

    def died(self, n):
        """A node process ended on its own during the run. With on_timeout = "hold" (the
        plant holds its command meanwhile) it is started again, at most MAX_RESTARTS
        times, and the run goes on: True. Else False (the run is lost)."""
        if self.on_timeout != "hold" or n.generation >= MAX_RESTARTS:
            return False
        n.expected_end = True
        t = self.run.progress.t
        new = self._replace(n)
        self._event("died", n.uav, how=describe_exit(n.returncode), t=t, restarted_pid=new.pid)
        self.run.ui.say(f"{n.name} (UAV {n.uav}, pid {n.pid}) {describe_exit(n.returncode)}"
                        + (f" at t = {t:g} s" if t is not None else "")
                        + f"; on_timeout = hold: started {new.name} (pid {new.pid}), which rejoins")
        return True
