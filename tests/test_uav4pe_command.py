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


def test_sim_conf_file_writes_into_out_with_a_name_of_every_setting(tmp_path):
    conf = tmp_path / "confs" / "mine.yaml"
    conf.parent.mkdir()
    conf.write_text(open(os.path.join(ROOT, "src", "uav4pe_mission_planner", "config", "conf0.yaml")).read()
                    .replace("name: conf0", "name: myconf"))
    out = tmp_path / "out"
    names = set()
    for extra in ([], ["--navigation", "navigation_as_run"], ["--vision"], ["--max-run-time", "20"],
                  ["--decision-period", "5"]):
        result = _run("sim", "--conf", str(conf), "--out", str(out), *extra)
        assert result.returncode == 0, result.stderr
        line = next(line for line in result.stdout.splitlines() if "files: " in line)
        printed = line.split("files: ")[1].split(" and ")
        assert all(os.path.isfile(path.strip()) and os.path.dirname(path.strip()) == str(out) for path in printed)
        names.add(os.path.basename(printed[1].strip()))
    assert sorted(os.listdir(conf.parent)) == ["mine.yaml"]  # nothing written beside the configuration
    assert names == {"myconf_map-16A_seed0.result.json", "myconf_map-16A_seed0_navigation_as_run.result.json",
                     "myconf_map-16A_seed0_vision.result.json", "myconf_map-16A_seed0_20s.result.json",
                     "myconf_map-16A_seed0_period5s.result.json"}


def test_sim_summary_names_the_actions(tmp_path):
    result = _run("sim", "--conf", "conf0", "--max-run-time", "30", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert "actions (StayOnGround 0, Hover 0, Explore 3, Inspect 0, Land 0)" in result.stdout
