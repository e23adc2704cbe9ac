"""The Ray executor, for real: a local two-node Ray cluster (a head and a second
node, each `ray start` with one CPU, on this machine) plays training rounds,
and a run through it must equal a local run bit for bit, also when a worker
is killed mid-round or the driver dies and the run resumes.

Without Ray installed these tests skip (CI installs it and runs them).
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from sos_soccer_env import _core
from sos_soccer_env.cli import main as sos_evolve
from sos_soccer_env.cluster import ray_executor

try:
    import ray  # noqa: F401

    HAVE_RAY = True
except ImportError:
    if os.environ.get("CI"):
        raise
    HAVE_RAY = False

needs_ray = pytest.mark.skipif(
    not HAVE_RAY,
    reason="Ray is not installed: pip install '.[ray]' in the checkout (CI installs it)",
)

DEFAULT_MATCH = json.dumps(json.loads(_core.default_config_json()))


# ---------------------------------------------------------------- without Ray


def test_play_games_equals_the_trainer(tmp_path):
    # A Python-backed round (the binding's executor bridge) gives the same run.
    args = ["train", "--population", "6", "--generations", "2", "--hidden", "2", "--quiet"]
    assert sos_evolve([*args, "--out", str(tmp_path / "a")]) == 0
    backend = ray_executor.LocalBackend(1)
    code = ray_executor.train_cli([*args, "--out", str(tmp_path / "b")], backend)
    assert code == 0
    same_run(tmp_path / "a", tmp_path / "b")
    # The Python API: flags as keywords.
    run = ray_executor.train(
        ray_executor.LocalBackend(), out=tmp_path / "c", population=6, generations=2, hidden=2,
        quiet=True,
    )  # fmt: skip
    assert run == tmp_path / "c"
    same_run(tmp_path / "a", run)
    with pytest.raises(RuntimeError, match="exit code"):
        ray_executor.train(ray_executor.LocalBackend(), out=tmp_path / "c", quiet=True)  # exists


@pytest.mark.parametrize("strategy", ["cmaes", "openai-es"])
def test_a_strategy_plays_its_games_through_the_executor_bridge(tmp_path, strategy):
    # CMA-ES and OpenAI-ES rank through the same executor: the Python-backed
    # one (what the Ray executor plugs into) gives the local run bit for bit.
    args = ["train", "--population", "6", "--generations", "2", "--hidden", "2", "--quiet",
            "--strategy", strategy, "--opponents", "chase"]  # fmt: skip
    assert sos_evolve([*args, "--out", str(tmp_path / "a")]) == 0
    backend = ray_executor.LocalBackend(1)
    assert ray_executor.train_cli([*args, "--out", str(tmp_path / "b")], backend) == 0
    same_run(tmp_path / "a", tmp_path / "b")
    checkpoint = json.loads((tmp_path / "b" / "checkpoint.json").read_text())
    assert checkpoint["strategy"]["kind"] == strategy


def test_play_games_rows_and_errors():
    rng = np.random.default_rng(1)
    genes = rng.normal(0, 1, (3, 120)).astype(np.float32)
    games = np.array([[0, 1, 7], [2, 0, 1 << 63], [1, 2, 9]], np.uint64)
    rows = ray_executor.play_games(genes, games, 2, DEFAULT_MATCH)
    assert rows.shape == (3, len(ray_executor.RESULT_COLUMNS)) and rows.dtype == np.uint64
    # Any split into batches, on any thread count, gives the same bits.
    parts = [
        ray_executor.play_games(genes, games[i : i + 1], 2, DEFAULT_MATCH, 2) for i in range(3)
    ]
    assert np.array_equal(np.concatenate(parts), rows)
    d = ray_executor.decode_results(rows)
    assert d["fitness"].dtype == np.float64 and (d["cycles"] == 300).all()
    with pytest.raises(ValueError, match="team 5"):
        ray_executor.play_games(genes, [[0, 5, 1]], 2, DEFAULT_MATCH)
    with pytest.raises(ValueError, match="120 columns"):
        ray_executor.play_games(genes, games, 3, DEFAULT_MATCH)
    with pytest.raises(ValueError, match="max_cycles"):
        ray_executor.play_games(genes, games, 2, {"max_cycles": 0})
    bad = genes.copy()
    bad[1, 4] = np.nan
    with pytest.raises(ValueError, match="team 1"):
        ray_executor.play_games(bad, games, 2, DEFAULT_MATCH)


def test_a_bad_backend_is_a_clear_error(tmp_path, capfd):
    class Wrong:
        def play_round(self, config_json, hidden, genes, games):
            return np.zeros((len(games) + 1, 21), np.uint64)

    args = ["train", "--population", "4", "--generations", "1", "--quiet"]
    assert ray_executor.train_cli([*args, "--out", str(tmp_path / "w")], Wrong()) == 1
    assert "play_round returned shape" in capfd.readouterr().err  # Rust writes to fd 2
    with pytest.raises(ValueError, match="play_round"):
        ray_executor.train_cli(args, object())


def test_without_ray_the_cli_names_the_extra(tmp_path, monkeypatch, capfd):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now fails
    code = sos_evolve(["train", "--executor", "ray", "--out", str(tmp_path / "r")])
    assert code == 1
    assert "pip install '.[ray]' in the sos-soccer checkout" in capfd.readouterr().err  # fd 2
    assert not (tmp_path / "r").exists()


def test_ray_starts_in_the_installed_package_folder_not_the_working_directory(
    tmp_path, monkeypatch
):
    """ray.init puts the driver's working directory first on the workers' sys.path: run
    from a checkout after a plain install, every worker imported the source folder
    (no _core) and every task failed. Ray now starts in the folder that holds the
    package the driver imported; the driver's working directory is kept."""
    import types

    seen = {}

    def init(address=None, **options):
        seen["cwd"] = os.getcwd()

    fake = types.SimpleNamespace(is_initialized=lambda: False, init=init,
                                 remote=lambda **options: lambda f: f)  # fmt: skip
    monkeypatch.setitem(sys.modules, "ray", fake)
    monkeypatch.chdir(tmp_path)
    ray_executor.RayExecutor()
    import sos_soccer_env

    assert Path(seen["cwd"]) == Path(sos_soccer_env.__file__).resolve().parents[1]
    assert Path.cwd() == tmp_path


def test_executor_flags_are_checked(capfd):
    # One clap definition in Rust parses them: usage errors (code 2) name what is allowed.
    assert sos_evolve(["train", "--executor", "spark"]) == 2
    assert "possible values: local, ray" in capfd.readouterr().err
    assert sos_evolve(["tournament", "x", "--executor", "ray"]) == 2
    assert "unexpected argument '--executor'" in capfd.readouterr().err
    assert sos_evolve(["train", "--address", "h:1"]) == 2
    assert "--address only applies to a Ray cluster: add --executor ray" in capfd.readouterr().err
    assert sos_evolve(["train", "--executor", "ray", "--games-per-task", "0"]) == 2
    assert "expected an integer >= 1" in capfd.readouterr().err
    assert sos_evolve(["train", "--help"]) == 0
    out = capfd.readouterr().out
    for flag in ("--executor <EXECUTOR>", "--address <ADDR>", "--games-per-task <N>", "--plot"):
        assert flag in out


# ---------------------------------------------------------------- on a cluster


def _free_ports(n: int) -> list[int]:
    socks = [socket.socket() for _ in range(n)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


class LocalCluster:
    """A head and a second node on this machine, each in its own process group."""

    def __init__(self, num_cpus: int = 1):
        ray_bin = Path(sys.executable).with_name("ray")
        self.temp = tempfile.mkdtemp(prefix="sosray")  # short: Ray's socket paths are bounded
        self.env = {
            **os.environ,
            # Token authentication (Ray >= 2.5x) with a token of this cluster only.
            "RAY_AUTH_TOKEN": secrets.token_hex(32),
            "RAY_USAGE_STATS_ENABLED": "0",
        }
        ports = _free_ports(14)
        self.address = f"127.0.0.1:{ports[0]}"
        common = ["--node-ip-address=127.0.0.1", f"--num-cpus={num_cpus}", "--disable-usage-stats"]

        def node_ports(q):
            return [
                f"--node-manager-port={q[0]}",
                f"--object-manager-port={q[1]}",
                f"--metrics-export-port={q[2]}",
                f"--dashboard-agent-listen-port={q[3]}",
                f"--dashboard-agent-grpc-port={q[4]}",
                f"--runtime-env-agent-port={q[5]}",
            ]

        head = [
            str(ray_bin), "start", "--head", f"--port={ports[0]}",
            f"--ray-client-server-port={ports[1]}", "--include-dashboard=false",
            f"--temp-dir={self.temp}", *common, *node_ports(ports[2:8]),
        ]  # fmt: skip
        second = [
            str(ray_bin), "start", f"--address={self.address}", *common, *node_ports(ports[8:])
        ]  # fmt: skip
        self.groups: list[int] = []
        try:
            for cmd in (head, second):
                # Its own session: every daemon it starts stays in this process group.
                p = subprocess.Popen(
                    cmd, env=self.env, start_new_session=True,
                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                )  # fmt: skip
                self.groups.append(p.pid)
                out, _ = p.communicate(timeout=90)
                if p.returncode != 0:
                    raise RuntimeError(f"{' '.join(cmd)} failed:\n{out[-3000:]}")
        except BaseException:
            self.stop()
            raise

    def pids(self) -> list[int]:
        """Processes of the cluster: both process groups and their children
        (Ray puts each worker in a process group of its own)."""
        parent, group = {}, {}
        for d in os.listdir("/proc"):
            if d.isdigit():
                try:
                    stat = Path(f"/proc/{d}/stat").read_text()
                    fields = stat[stat.rindex(")") + 2 :].split()
                    parent[int(d)], group[int(d)] = int(fields[1]), int(fields[2])
                except (OSError, ValueError):
                    pass
        found = {p for p, g in group.items() if g in self.groups}
        grew = True
        while grew:
            more = {p for p, pp in parent.items() if pp in found} - found
            found |= more
            grew = bool(more)
        return sorted(found)

    def task_workers(self) -> list[int]:
        """Workers running a game batch now (Ray names them after the task)."""
        busy = []
        for pid in self.pids():
            try:
                cmd = Path(f"/proc/{pid}/cmdline").read_bytes()
            except OSError:
                continue
            if cmd.startswith(b"ray::_play_batch"):
                busy.append(pid)
        return busy

    def stop(self):
        for sig in (signal.SIGTERM, signal.SIGKILL):
            for pid in self.pids():
                try:
                    os.kill(pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.time() + 5
            while self.pids() and time.time() < deadline:
                time.sleep(0.2)
        shutil.rmtree(self.temp, ignore_errors=True)


# The cluster tests run inside a network namespace of their own with only the loopback
# interface, so Ray (which otherwise advertises the machine's own address) cannot send a
# packet anywhere but 127.0.0.1. test_ray_cluster_in_a_loopback_only_namespace starts them.
IN_NETNS = os.environ.get("SOS_RAY_NETNS") == "1"


def test_ray_cluster_in_a_loopback_only_namespace():
    if IN_NETNS:
        pytest.skip("already inside the namespace")
    if not HAVE_RAY:
        pytest.skip("Ray is not installed: pip install '.[ray]' in the checkout")
    unshare = shutil.which("unshare")
    if unshare is None or os.geteuid() != 0:
        if os.environ.get("CI"):
            pytest.fail("the Ray cluster tests need root and unshare(1) for a private network")
        pytest.skip("needs root and unshare(1) to give the Ray cluster a loopback-only network")
    inner = (
        f"ip link set lo up && exec {sys.executable} -m pytest -q -p no:cacheprovider "
        f"{__file__} -k 'not namespace and (ray_run or killed or resumes or rollout)'"
    )
    done = subprocess.run(
        [unshare, "--net", "sh", "-c", inner],
        env={**os.environ, "SOS_RAY_NETNS": "1"},
        capture_output=True,
        text=True,
        timeout=600,
    )
    tail = (done.stdout + done.stderr)[-4000:]
    assert done.returncode == 0, tail
    assert " passed" in done.stdout and "skipped" not in done.stdout.splitlines()[-1], tail


@pytest.fixture(scope="module")
def cluster():
    if not HAVE_RAY:
        pytest.skip("Ray is not installed: pip install '.[ray]' in the checkout")
    if not IN_NETNS:
        pytest.skip("runs inside test_ray_cluster_in_a_loopback_only_namespace")
    c = LocalCluster()
    try:
        yield c
    finally:
        c.stop()
        assert not c.pids(), "the cluster's processes outlived it"


def run_cli(cluster, args, **popen):
    """The pip console script in a fresh driver process."""
    cmd = [sys.executable, "-m", "sos_soccer_env.cli", *map(str, args)]
    return subprocess.Popen(
        cmd, env=cluster.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **popen
    )


def finish(p, timeout=120):
    out, _ = p.communicate(timeout=timeout)
    assert p.returncode == 0, out[-4000:]
    return out


def same_run(a: Path, b: Path):
    """Champion, hall of fame and checkpoint bit for bit; the log but for wall times."""
    assert (a / "champion.json").read_bytes() == (b / "champion.json").read_bytes()
    hof = sorted(p.name for p in (a / "hall_of_fame").iterdir())
    assert hof == sorted(p.name for p in (b / "hall_of_fame").iterdir()) and hof
    for name in hof:
        assert (a / "hall_of_fame" / name).read_bytes() == (b / "hall_of_fame" / name).read_bytes()

    def log(d):
        lines = []
        for line in (d / "log.jsonl").read_text().splitlines():
            v = json.loads(line)
            v["wall_s"] = v["generation_s"] = 0
            lines.append(v)
        return lines

    assert log(a) == log(b) and log(a)

    def checkpoint(d):
        v = json.loads((d / "checkpoint.json").read_text())
        v["wall_s"] = 0
        v["config"]["out_dir"] = ""
        v.pop("checksum")  # covers the wall time and the out dir
        return v

    assert checkpoint(a) == checkpoint(b)


TRAIN = ["train", "--hidden", "2", "--seed", "11", "--quiet", "--hall-of-fame-interval", "1"]


@needs_ray
def test_ray_run_equals_local_run(cluster, tmp_path):
    args = [*TRAIN, "--population", "12", "--generations", "3"]
    assert sos_evolve([*args, "--out", str(tmp_path / "local")]) == 0
    out = finish(
        run_cli(
            cluster,
            [*args, "--out", tmp_path / "ray", "--executor", "ray", "--address", cluster.address,
             "--games-per-task", "5"],
        )  # fmt: skip
    )
    assert "trained 3 generations" in out
    same_run(tmp_path / "local", tmp_path / "ray")


@needs_ray
def test_a_worker_killed_mid_round_costs_a_retry(cluster, tmp_path):
    # Round robin of 16: 120 games a round, in tasks of 30 games (~0.1 s each).
    args = [*TRAIN, "--population", "16", "--generations", "3", "--ranking", "round-robin"]
    driver = run_cli(
        cluster,
        [*args, "--out", tmp_path / "ray", "--executor", "ray", "--address", cluster.address,
         "--games-per-task", "30"],
    )  # fmt: skip
    killed = []
    try:
        deadline = time.time() + 60
        while not killed and driver.poll() is None and time.time() < deadline:
            for pid in cluster.task_workers():
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
                break
            time.sleep(0.002)
        out = finish(driver)
    finally:
        if driver.poll() is None:
            driver.kill()
    assert killed, "no worker was caught running a task"
    assert "trained 3 generations" in out
    assert sos_evolve([*args, "--out", str(tmp_path / "local")]) == 0
    same_run(tmp_path / "local", tmp_path / "ray")


@needs_ray
def test_the_run_resumes_when_the_driver_dies(cluster, tmp_path):
    args = [*TRAIN, "--population", "12", "--generations", "5", "--checkpoint-interval", "1"]
    run = tmp_path / "ray"
    ray_flags = ["--executor", "ray", "--address", cluster.address, "--games-per-task", "6"]
    driver = run_cli(cluster, [*args, "--out", run, *ray_flags])
    try:
        deadline = time.time() + 60
        while time.time() < deadline and driver.poll() is None:
            try:
                cp = json.loads((run / "checkpoint.json").read_text())
                if cp["next_generation"] >= 2:
                    break
            except (OSError, ValueError):
                pass
            time.sleep(0.01)
        assert driver.poll() is None, "the run ended before the driver could be killed"
        driver.kill()
        driver.communicate()
    finally:
        if driver.poll() is None:
            driver.kill()
    out = finish(run_cli(cluster, ["train", "--resume", run, "--quiet", *ray_flags]))
    assert "trained 5 generations" in out
    assert sos_evolve([*args, "--out", str(tmp_path / "local")]) == 0
    same_run(tmp_path / "local", run)


@needs_ray
def test_rollout_actors_example(cluster):
    example = Path(__file__).parents[1] / "examples" / "ray_rollouts.py"
    p = subprocess.run(
        [sys.executable, str(example), "--address", cluster.address, "--actors", "2",
         "--envs", "2", "--steps", "40", "--rollouts", "2", "--players", "3"],
        env=cluster.env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    assert "'observations': (40, 2, 6, 13)" in p.stdout
    assert "env-steps/s" in p.stdout
