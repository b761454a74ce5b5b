"""`make lcm-java`'s jar decodes fcswarm logs in Java (what lcm-spy does with it): a Java
program built against the wheel's lcm.jar and the jar reads the synthetic log's truth_t
records with the same values as the Python reader."""

import os
import subprocess

import pytest

from synthetic import STEPS

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
JAR = os.path.join(ROOT, "build", "host", "lcmgen", "fcswarm_lcmtypes.jar")

READER = """
import fcswarm.truth_t;
import lcm.logging.Log;

public class ReadTruth {
    public static void main(String[] args) throws Exception {
        Log log = new Log(args[0], "r");
        int n = 0;
        while (true) {
            Log.Event ev;
            try { ev = log.readNext(); } catch (java.io.EOFException e) { break; }
            if (!ev.channel.equals("FCSWARM_TRUTH")) continue;
            truth_t t = new truth_t(ev.data);
            if (t.step == 137)
                System.out.println(t.uav[3].id + " " + t.uav[3].p[0] + " " + t.uav[3].p[1] + " " + t.uav[3].p[2]);
            n++;
        }
        System.out.println(n);
    }
}
"""


def test_the_java_types_decode_a_log(run, tmp_path):
    import lcm
    lcm_jar = os.path.join(os.path.dirname(os.path.dirname(lcm.__file__)), "share", "java", "lcm.jar")
    if not os.path.exists(JAR):
        pytest.fail(f"{JAR} missing (`make lcm-java` builds it; `make tools-tests` does first)")
    src = tmp_path / "ReadTruth.java"
    src.write_text(READER)
    cp = f"{lcm_jar}:{JAR}"
    subprocess.run(["javac", "-cp", cp, "-d", str(tmp_path), str(src)], check=True, timeout=120)
    r = subprocess.run(["java", "-cp", f"{cp}:{tmp_path}", "ReadTruth", run.path], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    first, count = r.stdout.split("\n")[:2]
    uid, *p = first.split()
    assert int(uid) == 4 and int(count) == STEPS
    assert [float(x) for x in p] == run.state(137, 3)[0].tolist()
