"""`python -m multilift.bench` refuses bad training-benchmark options before timing anything."""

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
])
def test_bad_seeds_options_fail_before_any_benchmark(args, key, capsys, tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        bench.main(["--teams", "3", *args, "--memory-teams", "--out", str(tmp_path)])
    assert exit_info.value.code == 2
    assert key in capsys.readouterr().err
    assert not any(tmp_path.iterdir())
