"""The MAVLink benchmark runs end to end and reports consistent counts (no timing asserts)."""
from uav4pe_hardware.bench_mavlink import main, run


def test_benchmark_counts_are_consistent(tmp_path, capsys):
    result = run(commands=5, seconds=1.0, use_process=False, response_steps=1)
    assert result["command_rtt_ms"]["n"] == 5 and result["command_rtt_ms"]["min"] > 0
    setpoints = result["setpoints"]
    assert setpoints["sent"] > 0 and 0 <= setpoints["received"] <= setpoints["sent"] + 1
    assert result["positions"]["received"] > 0 and result["positions"]["sequence_gaps"] >= 0
    assert result["setpoint_response_ms"]["n"] >= 1


def test_benchmark_rejects_bad_arguments(capsys):
    import pytest
    with pytest.raises(SystemExit):
        main(["--commands", "0"])
    assert "--commands must be >= 1" in capsys.readouterr().err
