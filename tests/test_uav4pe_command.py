"""The ./uav4pe launcher: --help lists the UAV4PE commands; an unknown command is named."""
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAUNCHER = os.path.join(ROOT, "uav4pe")


def _run(*args):
    return subprocess.run([LAUNCHER, *args], capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)


def test_help_lists_every_command_with_its_purpose():
    result = _run("--help")
    assert result.returncode == 0, result.stderr
    assert "exec [-cl]" not in result.stdout + result.stderr  # not bash's help of its exec builtin
    listed = {line.split()[0]: line for line in result.stdout.split("UAV4PE commands:")[1].strip().splitlines()}
    src = os.path.join(ROOT, "src")
    scripts = sorted(name[len("uav4pe-"):] for package in os.listdir(src)
                     if os.path.isdir(os.path.join(src, package, "scripts"))
                     for name in os.listdir(os.path.join(src, package, "scripts")) if name.startswith("uav4pe-"))
    assert sorted(listed) == scripts and {"sim", "experiments"} <= set(listed)
    assert all(len(line.split()) > 2 for line in listed.values()), "every command says what it does"
    assert "headless mission" in listed["sim"]
    assert _run("-h").stdout == result.stdout
    bare = _run()
    assert bare.returncode == 2 and "UAV4PE commands:" in bare.stdout


def test_unknown_command_is_named():
    result = _run("no-such-command-uav4pe")
    assert result.returncode == 127
    assert result.stderr.strip() == ("uav4pe: unknown command 'no-such-command-uav4pe': neither a UAV4PE command "
                                     "nor a program on PATH (./uav4pe --help lists them)")


def test_sim_summary_names_the_actions(tmp_path):
    result = _run("sim", "--conf", "conf0", "--max-run-time", "30", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert "actions (StayOnGround 0, Hover 0, Explore 3, Inspect 0, Land 0)" in result.stdout
