"""A one-node Slurm cluster in a temporary folder, for the `slurm` tests.

munged, slurmctld and slurmd run in the foreground as children of the test, on
127.0.0.1 only, with their own key, socket, slurm.conf (SLURM_CONF), state, spool and
log folders and free ports: nothing outside the folder is read or changed. They are
stopped by their process ids when the `with` block ends, however it ends, and get
SIGKILL from the kernel if the test process itself dies (PR_SET_PDEATHSIG).

Where the daemons cannot start (no Slurm or munge installed, no permission, a node
that never comes up), entering the block raises ClusterUnavailable with the reason.
"""

import ctypes
import getpass
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time

SKIP = 77  # ctest SKIP_RETURN_CODE


class ClusterUnavailable(Exception):
    pass


def _die_with_parent():
    # Linux prctl(PR_SET_PDEATHSIG, SIGKILL): a daemon never outlives its test.
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class SlurmCluster:
    def __init__(self, cpus=None):
        self.cpus = cpus or os.cpu_count() or 1
        self.procs = []
        self.dir = None
        self.env = None

    # --- the daemons --------------------------------------------------------------
    def __enter__(self):
        try:
            self._start()
        except BaseException:
            self.stop()
            raise
        return self

    def __exit__(self, *exc):
        self.stop()
        return False

    def _start(self):
        for tool in ("munged", "slurmctld", "slurmd", "sbatch", "sinfo", "squeue", "scontrol", "scancel"):
            if not shutil.which(tool) and not os.path.exists("/usr/sbin/" + tool):
                raise ClusterUnavailable(tool + " is not installed (Debian: slurm-wlm munge)")
        self.dir = tempfile.mkdtemp(prefix="ibatm_slurm_")
        os.chmod(self.dir, 0o755)
        d = self.dir
        for sub in ("munge", "state", "spool", "log"):
            os.makedirs(os.path.join(d, sub))
        os.chmod(os.path.join(d, "munge"), 0o700)
        key = os.path.join(d, "munge", "munge.key")
        with open(key, "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(key, 0o400)
        sock = os.path.join(d, "munge", "socket")
        self._spawn("munged", ["munged", "-F", "--force", "--key-file=" + key, "--socket=" + sock,
                               "--pid-file=" + os.path.join(d, "munge", "pid"),
                               "--log-file=" + os.path.join(d, "log", "munged.log"),
                               "--seed-file=" + os.path.join(d, "munge", "seed")])
        self._wait(lambda: os.path.exists(sock), 10, "munged made no socket")

        host = socket.gethostname().split(".")[0]
        user = getpass.getuser()
        conf = os.path.join(d, "slurm.conf")
        with open(conf, "w") as f:
            f.write(f"""# written by tests/slurm/slurm_cluster.py
ClusterName=ibatmtest
SlurmctldHost={host}(127.0.0.1)
SlurmUser={user}
AuthType=auth/munge
AuthInfo=socket={sock}
CredType=cred/munge
SlurmctldPort={_free_port()}
SlurmdPort={_free_port()}
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/log/slurmctld.log
SlurmdLogFile={d}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SchedulerType=sched/builtin
SchedulerParameters=kill_invalid_depend
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
InactiveLimit=0
KillWait=2
MinJobAge=600
NodeName={host} NodeAddr=127.0.0.1 CPUs={self.cpus} RealMemory=4000 State=UNKNOWN
PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP
""")
        self.env = dict(os.environ, SLURM_CONF=conf)
        self._spawn("slurmctld", ["slurmctld", "-D", "-i"])
        self._wait(lambda: self._ok(["scontrol", "ping"]), 20, "slurmctld did not answer")
        self._spawn("slurmd", ["slurmd", "-D"])
        self._wait(lambda: "idle" in self.run(["sinfo", "-h", "-o", "%T"], check=False), 30,
                   "the node did not come up idle")

    def _spawn(self, name, argv):
        if not shutil.which(argv[0]):
            argv = ["/usr/sbin/" + argv[0]] + argv[1:]
        log = open(os.path.join(self.dir, "log", name + ".out"), "w")
        try:
            p = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=self.env or os.environ,
                                 preexec_fn=_die_with_parent)
        except OSError as e:
            raise ClusterUnavailable(f"cannot start {name}: {e}")
        self.procs.append((name, p))

    def _ok(self, argv):
        return subprocess.run(argv, env=self.env, capture_output=True).returncode == 0

    def _wait(self, ready, seconds, what):
        end = time.time() + seconds
        while time.time() < end:
            for name, p in self.procs:
                if p.poll() is not None:
                    raise ClusterUnavailable(f"{name} exited ({p.returncode}): {self.log_tail(name)}")
            if ready():
                return
            time.sleep(0.2)
        raise ClusterUnavailable(what + " within %d s: " % seconds + self.log_tail(self.procs[-1][0]))

    def log_tail(self, name, lines=8):
        text = ""
        for f in (name + ".out", name + ".log"):
            try:
                with open(os.path.join(self.dir, "log", f)) as fh:
                    text += "".join(fh.readlines()[-lines:])
            except OSError:
                pass
        return text.strip() or "(no log)"

    def stop(self):
        # Jobs first (their processes are slurmd's), then the daemons, newest first.
        if self.env and any(n == "slurmctld" and p.poll() is None for n, p in self.procs):
            subprocess.run(["scancel", "--user=" + getpass.getuser()], env=self.env, capture_output=True)
        for name, p in reversed(self.procs):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        self.procs = []
        if self.dir and os.environ.get("IBATM_KEEP_SLURM_DIR") != "1":
            shutil.rmtree(self.dir, ignore_errors=True)

    # --- for the tests --------------------------------------------------------------
    def run(self, argv, check=True, **kw):
        r = subprocess.run(argv, env=self.env, capture_output=True, text=True, **kw)
        if check and r.returncode != 0:
            raise RuntimeError(f"{' '.join(argv)} failed ({r.returncode}): {r.stdout}{r.stderr}")
        return r.stdout

    def job_states(self, job_id):
        """{"JOBID" or "JOBID_TASK": state} of a job or array, from scontrol; "NEVER" for
        a job whose dependency can no longer be met."""
        out = self.run(["scontrol", "-o", "show", "job", str(job_id)], check=False)
        states = {}
        for line in out.splitlines():
            f = dict(kv.split("=", 1) for kv in line.split() if "=" in kv)
            if "JobState" not in f:
                continue
            key = f["ArrayJobId"] + "_" + f["ArrayTaskId"] if "ArrayTaskId" in f else f.get("JobId", "")
            never = f["JobState"] == "PENDING" and f.get("Reason") == "DependencyNeverSatisfied"
            states[key] = "NEVER" if never else f["JobState"]
        return states

    def wait_done(self, job_ids, seconds=120):
        """Waits until no job of job_ids is pending or running; returns their states."""
        end = time.time() + seconds
        while time.time() < end:
            states = {}
            for j in job_ids:
                states.update(self.job_states(j))
            if states and all(s not in ("PENDING", "RUNNING", "CONFIGURING", "COMPLETING") for s in states.values()):
                return states
            time.sleep(0.3)
        raise RuntimeError(f"jobs {job_ids} still not done after {seconds} s: {states}")
