"""`python -m multilift.bench`: bad options are refused before anything is timed, and how a row
is timed."""

import json
import time

import pytest

from multilift import bench


@pytest.mark.parametrize("args, key", [
    (["--train-filters", "1.5"], "train.advantage_filter=1.5"),
    (["--train-dtypes", "fp8"], "train.network_dtype='fp8'"),
])
def test_bad_training_options_fail_before_any_benchmark(args, key, capsys, tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        bench.main(["--teams", "3", "--train-envs", "4", "--out", str(tmp_path), *args])
    assert exit_info.value.code == 2
    assert key in capsys.readouterr().err
    assert not any(tmp_path.iterdir())  # the env rows did not run either


@pytest.mark.parametrize("args, key", [
    (["--memory-teams", "3", "--memory-microbatches", "1", "7"],
     "train.microbatches=7 does not divide"),
    (["--memory-teams", "1"], "team.num_mavs=1 must be an integer in [2, 8]"),
])
def test_bad_memory_options_fail_before_any_benchmark(args, key, capsys, tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        bench.main(["--teams", "3", *args, "--out", str(tmp_path)])
    assert exit_info.value.code == 2
    assert key in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("args, key", [
    (["--seeds", "0"], "--seeds [0]: seed counts must be >= 1"),
    (["--seeds", "2", "--seeds-envs", "0"], "train.num_envs=0"),
    (["--seeds", "2", "--seeds-dtype", "float16"], "train.network_dtype='float16'"),
    (["--seeds", "2", "--seeds-critic-samples", "per_env"], "train.critic_samples='per_env'"),
    (["--eval-seeds", "0"], "--eval-seeds [0] (each >= 1)"),
    (["--eval-seeds", "2", "--eval-scenario", "moon"], "--eval-scenario 'moon' (one of"),
    (["--eval-seeds", "2", "--eval-repetitions", "0"], "--eval-repetitions 0 (>= 1)"),
])
def test_bad_seeds_and_eval_options_fail_before_any_benchmark(args, key, capsys, tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        bench.main(["--teams", "3", *args, "--memory-teams", "--out", str(tmp_path)])
    assert exit_info.value.code == 2
    assert key in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


@pytest.mark.slow
def test_eval_rows_time_one_program_and_one_by_one(tmp_path):
    bench.main(["--teams", "--memory-teams", "--eval-seeds", "2", "--eval-duration", "0.1",
                "--eval-repetitions", "1", "--repeats", "1", "--out", str(tmp_path)])
    rows = json.loads((tmp_path / "bench_eval_cpu.json").read_text())["rows"]
    assert [(r["seeds"], r["mode"]) for r in rows] == [(2, "one program"), (2, "one by one")]
    assert all(r["first_call_s"] > 0 and r["median_ms"] > 0 for r in rows)


def test_first_call_is_timed_apart_from_the_median_of_the_rest():
    """The first call (compile or cache load) is reported, and kept out of the rate."""
    delays = iter([0.3, 0.02, 0.05, 0.02])

    def call():
        time.sleep(next(delays))
        return 0

    first, median = bench.first_and_median(call, repeats=3)
    assert 0.3 <= first < 0.5
    assert 0.02 <= median < 0.05  # the median later call, not the mean nor the first


def test_every_finished_row_is_on_disk_before_the_next_is_measured(tmp_path, monkeypatch):
    """A process cut at a time limit (here: the third row raises) leaves the rows it finished
    in the report, not nothing, with the XLA flags its programs ran under."""
    monkeypatch.setenv("XLA_FLAGS", "--xla_gpu_triton_gemm_any=true")
    def rows():
        yield {"program": "2 seeds", "env_steps_per_s": 2.0}
        assert json.loads((tmp_path / "bench_seeds_x.json").read_text())["rows"] == [
            {"program": "2 seeds", "env_steps_per_s": 2.0}]
        yield {"program": "single seed", "env_steps_per_s": 1.0}
        raise KeyboardInterrupt  # the time limit's signal, mid-row

    with pytest.raises(KeyboardInterrupt):
        bench.record("seeds_x", rows(), tmp_path, "python -m multilift.bench --seeds 2")
    record = json.loads((tmp_path / "bench_seeds_x.json").read_text())
    assert [r["program"] for r in record["rows"]] == ["2 seeds", "single seed"]
    assert record["command"] == "python -m multilift.bench --seeds 2"
    assert record["xla_flags"] == "--xla_gpu_triton_gemm_any=true"
    text = (tmp_path / "bench_seeds_x.md").read_text()
    assert "| single seed" in text and "XLA_FLAGS: `--xla_gpu_triton_gemm_any=true`" in text
    assert bench.record("seeds_y", iter([{"a": 1}]), tmp_path, "c") == [{"a": 1}]
