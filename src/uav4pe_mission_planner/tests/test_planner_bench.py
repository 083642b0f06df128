"""The benchmark script runs end to end on a tiny budget and reports both solvers (it is not a speed test)."""
import json
import sys

from uav4pe_mission_planner import bench


def test_bench_prints_both_solvers_and_writes_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    code = bench.main(["--queries", "50", "--depth", "5", "--decisions", "3", "--python-decisions", "1",
                       "--pomdp-py-decisions", "1", "--no-cold-compile", "--json", str(out)])
    assert code == 0
    text = capsys.readouterr().out
    assert "compiled POMCP (numba)" in text and "pomdp-py POMCP" in text and "generic POMCP" in text
    results = json.loads(out.read_text())
    assert results["compiled"]["queries"] == 150 and results["compiled"]["tree_memory_constant"] is True
    assert results["compiled"]["sims_per_s"] > 0
    if "error" not in results["pomdp_py"]:
        assert "ratio compiled / pomdp-py" in text and results["pomdp_py"]["queries"] > 0


def test_bench_without_pomdp_py_says_how_to_install(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "pomdp_py", None)  # makes `import pomdp_py` raise ImportError
    code = bench.main(["--queries", "20", "--depth", "3", "--decisions", "1", "--python-decisions", "1",
                       "--pomdp-py-decisions", "1", "--no-cold-compile"])
    assert code == 0
    text = capsys.readouterr().out
    assert "./setup.sh development" in text


def test_bench_rejects_a_malformed_config(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\n")
    assert bench.main(["--config", str(bad), "--no-cold-compile"]) == 1
    assert capsys.readouterr().err.startswith("error: %s" % bad)
