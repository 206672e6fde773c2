"""The recipes of experiments/ refuse a bad setting by name before they start anything, and
their dry runs print command lines whose overrides compose and validate."""

import csv
import io
import os
import shutil
import subprocess
import tarfile
from pathlib import Path

import pytest

from multilift.pipeline.config import configure
from multilift.pipeline.evaluation import configure_eval
from tests.ablation.test_config import ABLATIONS, compose_config, swept

REPO = Path(__file__).resolve().parents[1]
POLICY = "reports/policies/paper_accbr_partial_h3"


def _recipe(script: str, env: dict, check: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run(["bash", f"experiments/{script}"], cwd=REPO, capture_output=True,
                          text=True, timeout=60, env={**os.environ, **env})
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


def _dry_run(script: str, **env: str) -> list[list[str]]:
    """The command lines a recipe would run, split into words (DRY_RUN=true: nothing runs)."""
    proc = _recipe(script, {"DRY_RUN": "true", **env})
    return [line.split() for line in proc.stdout.splitlines()]


def _overrides(words: list[str], module: str) -> list[str]:
    """The overrides after `python3 -m <module>`."""
    at = words.index(module)
    assert words[at - 2:at] == ["python3", "-m"]
    return words[at + 1:]


@pytest.mark.parametrize("script, env, message", [
    ("ablations.sh", {"MAX_JOBS": "three"}, "MAX_JOBS=three must be a positive integer"),
    ("ablations.sh", {"SEEDS": "0"}, "SEEDS=0 must be a positive integer"),
    ("ablations.sh", {"PARALLEL": "yes"}, "PARALLEL=yes must be true or false"),
    ("ablations.sh", {"SNAPSHOT_S": "-1"}, "SNAPSHOT_S=-1 must be a positive integer"),
    ("ablations.sh", {"DRAIN_AT_S": "5m"}, "DRAIN_AT_S=5m must be a positive integer"),
    ("ablations.sh", {"VIDEO": "no"}, "VIDEO=no must be true or false"),
    ("ablations.sh", {"SEEDS_critic": "0"}, "SEEDS_critic=0 must be a positive integer"),
    ("ablations.sh", {"BUDGET_critic": "3e8"}, "BUDGET_critic=3e8 must be a positive integer"),
    ("ablations.sh", {"BUDGET_critics": "301989888"},
     "BUDGET_critics names an ablation: 'critics' is not one of: action_space critic"),
    ("ablations.sh", {"CRITIC_SAMPLES": "shared"}, "CRITIC_SAMPLES: 'shared' is not one"),
    ("ablations.sh", {"NETWORK_DTYPE": "float16"}, "NETWORK_DTYPE: 'float16' is not one"),
    ("ablations.sh", {"ABLATIONS": "critic teamsize"},
     "ABLATIONS: 'teamsize' is not one of: action_space critic history observation team_size"),
    ("ablations.sh", {"EXTRA_teamsize": "train.microbatches=2"},
     "EXTRA_teamsize names an ablation: 'teamsize' is not one of: action_space critic"),
    ("ablations.sh", {"TRITON_GEMM": "off"}, "TRITON_GEMM=off must be true or false"),
    ("bench_seeds_gpu.sh", {"TRITON_GEMM": "0"}, "TRITON_GEMM=0 must be true or false"),
    ("tune.sh", {"TUNE_LIMIT_S": "9m"}, "TUNE_LIMIT_S=9m must be a positive integer"),
    ("tune.sh", {"DRY_RUN": "1"}, "DRY_RUN=1 must be true or false"),
    ("paper.sh", {"BUDGET": "1e9"}, "BUDGET=1e9 must be a positive integer"),
    ("paper.sh", {"BUDGET": "201326592 104857600"},
     "BUDGET=201326592 104857600 must be a positive integer, or several rising ones"),
    ("paper.sh", {"BUDGET": " "}, "BUDGET is empty"),
    ("eval_gazebo_like.sh", {"CONTROLLERS": "policy mpc"},
     "CONTROLLERS: 'mpc' is not one of: policy geometric nmpc"),
    ("eval_gazebo_like.sh", {"SCENARIOS": "hover figure8"}, "SCENARIOS: 'figure8' is not one"),
    ("eval_gazebo_like.sh", {"CORE": "one"}, "CORE=one must be a core number"),
])
def test_bad_settings_fail_before_anything_runs(script, env, message, tmp_path):
    out = tmp_path / "out"
    proc = _recipe(script, {"OUT": str(out), **env}, check=False)
    assert proc.returncode == 2
    assert message in proc.stderr
    assert not out.exists()  # nothing started: no output folder, no hardware probe


def _recipe_xla_flags(**env: str) -> list[str]:
    """XLA_FLAGS as experiments/xla_flags.sh leaves it, from the environment `env`, split."""
    script = "source experiments/check_env.sh; source experiments/xla_flags.sh; echo $XLA_FLAGS"
    base = {k: v for k, v in os.environ.items() if k not in ("XLA_FLAGS", "TRITON_GEMM")}
    return subprocess.run(["bash", "-c", script], cwd=REPO, capture_output=True, text=True,
                          timeout=30, env={**base, **env}, check=True).stdout.split()


def test_the_gpu_recipes_add_their_gemm_flag_to_the_callers_flags_once():
    flag = "--xla_gpu_triton_gemm_any=true"
    assert _recipe_xla_flags() == [flag]
    assert _recipe_xla_flags(XLA_FLAGS="--xla_gpu_deterministic_ops=true") == [
        "--xla_gpu_deterministic_ops=true", flag]
    assert _recipe_xla_flags(XLA_FLAGS=flag) == [flag]
    assert _recipe_xla_flags(TRITON_GEMM="false", XLA_FLAGS="--a=1") == ["--a=1"]


def test_only_xla_flags_sh_sets_the_recipes_xla_flags():
    """One place for the flags: the benchmark rows time the programs the cells trained."""
    sources = {p.name: p.read_text() for p in (REPO / "experiments").glob("*.sh")}
    setting = [name for name, text in sources.items() if "XLA_FLAGS=" in text]
    assert setting == ["xla_flags.sh"]
    for name in ("ablations.sh", "paper.sh", "tune.sh", "bench_seeds_gpu.sh"):
        assert 'source "$(dirname "$0")/xla_flags.sh"' in sources[name], name


def test_ablation_settings_reach_only_their_own_sweep():
    before = set((REPO / "runs").rglob("*")) if (REPO / "runs").exists() else set()
    sweeps = {_overrides(w, "multilift.run")[0]: _overrides(w, "multilift.run")[1:]
              for w in _dry_run("ablations.sh", SEEDS_team_size="1", BUDGET="1024",
                                EXTRA_team_size="train.microbatches=2", BUDGET_critic="2048",
                                ABLATIONS="team_size critic")}
    assert list(sweeps) == ["+ablation=team_size", "+ablation=critic"]
    team, critic = sweeps["+ablation=team_size"], sweeps["+ablation=critic"]
    assert "ablation.seeds=1" in team and "train.microbatches=2" in team
    assert "ablation.seeds=3" in critic and "train.microbatches=2" not in critic
    # The suite's critic samples and network dtype ...
    assert {"train.critic_samples=per_state", "train.network_dtype=bfloat16"} <= set(team)
    for key in ("train.critic_samples", "train.network_dtype"):  # ... but the critic's defaults
        assert not any(a.startswith(key) for a in critic), key
    # The critic's float32 cells one seed per program; the others' seeds as one program.
    assert "ablation.seeds_per_program=1" in critic
    assert not any(a.startswith("ablation.seeds_per_program") for a in team)
    assert "ablation.budget_env_steps=1024" in team  # BUDGET, and the critic's own budget
    assert "ablation.budget_env_steps=2048" in critic
    assert not any(a.startswith("ablation.budget_env_steps=1024") for a in critic)
    assert "hydra.sweep.dir=runs/ablations/critic" in critic
    for sweep in (team, critic):  # no videos: the report would not keep them
        assert "ablation.video=false" in sweep
    after = set((REPO / "runs").rglob("*")) if (REPO / "runs").exists() else set()
    assert after == before  # a dry run starts nothing


@pytest.mark.parametrize("ablation", ABLATIONS)
def test_every_ablation_cell_of_the_published_command_composes_and_validates(ablation,
                                                                             tmp_path):
    (words,) = _dry_run("ablations.sh", ABLATIONS=ablation, RETRY="true",
                        EXTRA_team_size="train.microbatches=2")
    kept = [a for a in _overrides(words, "multilift.run") if not a.startswith("hydra.")]
    axis, values = swept(ablation, *kept[1:])
    for value in values:  # configure refuses a bad key or value by name
        configure(compose_config([*kept, f"{axis}={value}"]), tmp_path)


def test_tune_study_command_composes_with_its_sweeper(tmp_path):
    (words,) = _dry_run("tune.sh", N_TRIALS="3", TUNE_SWEEP_S="100")
    args = _overrides(words, "multilift.run")
    assert args[0] == "-m"
    cfg = compose_config(args[1:], hydra_config=True)
    assert cfg.hydra.sweeper.n_trials == 3 and cfg.hydra.sweeper.timeout_s == 100
    configure(compose_config([a for a in args[1:] if not a.startswith("hydra.")]), tmp_path)


def test_paper_recipe_starts_then_resumes_and_refuses_changes_to_a_resumed_run(tmp_path):
    run = tmp_path / "paper"
    (new,) = _dry_run("paper.sh", RUN=str(run), EXTRA="train.advantage_filter=0")
    args = _overrides(new, "multilift.run")
    assert f"hydra.run.dir={run}" in args and "train.advantage_filter=0" in args
    cfg, _, _, train_cfg = configure(
        compose_config([a for a in args if not a.startswith("hydra.")]), tmp_path)
    assert train_cfg.total_env_steps == 157286400 and train_cfg.network_dtype == "bfloat16"
    assert cfg.evaluation.every == 50
    (run / "checkpoints").mkdir(parents=True)
    (resumed,) = _dry_run("paper.sh", RUN=str(run), BUDGET="262144000")
    assert _overrides(resumed, "multilift.run") == [f"resume={run}",
                                                    "train.total_env_steps=262144000"]
    proc = _recipe("paper.sh", {"RUN": str(run), "EXTRA": "seed=1", "DRY_RUN": "true"},
                   check=False)
    assert proc.returncode == 2 and "EXTRA=seed=1 cannot change a resumed run" in proc.stderr


def test_paper_recipe_trains_seeds_as_one_program_and_resumes_the_set(tmp_path):
    run = tmp_path / "paper3"
    (new,) = _dry_run("paper.sh", RUN=str(run), SEEDS="3")
    args = _overrides(new, "multilift.run")
    assert "seed=[0,1,2]" in args
    (single,) = _dry_run("paper.sh", RUN=str(run))
    assert not any(a.startswith("seed=") for a in _overrides(single, "multilift.run"))
    (run / "seed=0" / "checkpoints").mkdir(parents=True)
    (resumed,) = _dry_run("paper.sh", RUN=str(run), SEEDS="3")
    assert _overrides(resumed, "multilift.run")[0] == f"resume={run}"


def test_paper_recipe_trains_to_each_of_several_budgets_in_turn(tmp_path):
    run = tmp_path / "paper3"
    first, second = _dry_run("paper.sh", RUN=str(run), SEEDS="3", BUDGET="104857600 201326592")
    args = _overrides(first, "multilift.run")
    assert "train.total_env_steps=104857600" in args and "seed=[0,1,2]" in args
    assert _overrides(second, "multilift.run") == [f"resume={run}",
                                                   "train.total_env_steps=201326592"]


@pytest.mark.slow
def test_paper_recipe_archives_each_stage_without_checkpoints(tmp_path):
    """Two seeds at tiny shapes to 64, then on to 128 env steps, archived into OUT."""
    run, out = tmp_path / "runs" / "p2", tmp_path / "out"
    tiny = ("train.num_envs=4 train.rollout_steps=8 train.epochs=1 train.minibatches=2 "
            "train.actor_hidden=[16] train.critic_hidden=[16] evaluation.episodes=2")
    proc = subprocess.run(
        ["bash", "experiments/paper.sh"], cwd=REPO, capture_output=True, text=True, timeout=900,
        env={**os.environ, "RUN": str(run), "OUT": str(out), "SEEDS": "2", "BUDGET": "64 128",
             "LIMIT_S": "800", "EXTRA": tiny, "JAX_PLATFORMS": "cpu"})
    assert proc.returncode == 0, proc.stderr
    assert sorted(f.name for f in out.iterdir()) == ["p2.tgz", "p2_128.tgz", "p2_64.tgz"]
    for name, steps in [("p2_64.tgz", 64), ("p2_128.tgz", 128), ("p2.tgz", 128)]:
        with tarfile.open(out / name) as archive:
            members = archive.getnames()
            assert not any("checkpoints" in m for m in members)
            for seed in (0, 1):
                metrics = archive.extractfile(f"p2/seed={seed}/metrics.csv").read().decode()
                last = list(csv.DictReader(io.StringIO(metrics)))[-1]
                assert int(last["charts/env_steps"]) == steps, (name, seed)
    assert (run / "seed=0" / "checkpoints").is_dir()  # they stay on the machine


def test_evaluation_recipe_skips_scored_scenarios_and_its_commands_validate(tmp_path):
    scored = tmp_path / "eval" / "gazebo_like" / "hover"
    scored.mkdir(parents=True)
    (scored / "summary.json").write_text("{}")
    lines = _dry_run("eval_gazebo_like.sh", RUN=str(tmp_path), CONTROLLERS="policy",
                     SCENARIOS="hover setpoint")
    assert [w[4] for w in lines] == ["scenario=setpoint"]  # hover has its summary
    forced = _dry_run("eval_gazebo_like.sh", FORCE="true", SCENARIOS="hover")
    assert [w[0] for w in forced] == ["python3", "python3", "taskset"]
    for words in forced:  # each controller's overrides, on the committed headline policy
        args = _overrides(words, "multilift.eval")
        assert f'run="{POLICY}"' in args and "eval=gazebo_like" in args
        configure_eval(args)
    assert "repetitions=1" in forced[2]  # the NMPC's hover: one repetition
    (ring,) = _dry_run("eval_gazebo_like.sh", FORCE="true", CONTROLLERS="policy",
                       SCENARIOS="figure_eight", POLICY_LAYOUT="default")
    args = _overrides(ring, "multilift.eval")
    assert args[-1] == f'out="{POLICY}/eval/gazebo_like_layout_default/figure_eight"'
    configure_eval(args)  # the scenario's hardware basket replaced by the polygon
    # A seed set's folder (`seed=<s>`) passes Hydra's grammar quoted.
    seed_folder = tmp_path / "set" / "seed=1"
    shutil.copytree(REPO / POLICY, seed_folder, ignore=shutil.ignore_patterns("eval", "seeds"))
    (words,) = _dry_run("eval_gazebo_like.sh", RUN=str(seed_folder), CONTROLLERS="policy",
                        SCENARIOS="hover")
    args = _overrides(words, "multilift.eval")
    assert args[-1] == f'out="{seed_folder}/eval/gazebo_like/hover"'
    configure_eval(args)


def test_gpu_entry_points_import_without_the_host_only_packages():
    """The GPU recipes call `multilift.run`, `multilift.bench` and `multilift.report` (the
    sweeps' tables) on a machine that has only its image's packages and the carried wheels.
    CasADi (the NMPC baseline), imageio-ffmpeg (MP4), PyOpenGL, SQLAlchemy with Alembic (an
    Optuna study's storage) and zstandard with lz4 (MCAP's compressors) are not carried
    (reports/provenance.md, "Still to run"): training, evaluation of a policy, the benchmark
    and the tables must import without them, and need them only where the NMPC, a video, a
    study or an MCAP log is asked for."""
    code = ("import sys\n"
            "sys.modules.update(casadi=None, imageio_ffmpeg=None, OpenGL=None, glfw=None,\n"
            "                   sqlalchemy=None, alembic=None, zstandard=None)\n"
            "sys.modules['lz4'] = sys.modules['lz4.frame'] = None\n"
            "import multilift.run, multilift.bench, multilift.ablation.cell\n"
            "import multilift.report.__main__\n"
            "from multilift.eval.controllers import make_controller\n"
            "make_controller({'name': 'nmpc'}, None)\n")
    proc = subprocess.run(["python", "-c", code], cwd=REPO, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr


def _stub_machine(root: Path, cache_bytes: int) -> dict:
    """A copy of the recipes under `root`, with a `python3` whose sweep writes one compile-cache
    entry of `cache_bytes` random bytes (after noting whether the cache held entries before)
    and one finished cell, and a `nvidia-smi` that prints a name: ablations.sh's own shell
    code runs, nothing of the package."""
    shutil.copytree(REPO / "experiments", root / "experiments")
    shutil.copytree(REPO / "conf" / "ablation", root / "conf" / "ablation")
    bin_dir = root / "bin"
    bin_dir.mkdir()
    (bin_dir / "nvidia-smi").write_text("#!/bin/sh\necho 'Stub GPU, 1 MiB'\n")
    (bin_dir / "python3").write_text(
        "#!/bin/sh\n"
        'case "$*" in *multilift.run*)\n'
        "  cache=runs/ablations/critic/jax_cache\n"  # the sweep's (ablation.compilation_cache)
        '  ls "$cache" > runs/cache_before.txt 2>/dev/null\n'
        '  mkdir -p "$cache" runs/ablations/critic/cell\n'
        f'  head -c {cache_bytes} /dev/urandom > "$cache/jit_step-$$"\n'
        "  echo '{}' > runs/ablations/critic/cell/summary.json;;\n"
        "esac\n")
    for stub in bin_dir.iterdir():
        stub.chmod(0o755)
    return {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}", "ABLATIONS": "critic",
            "OUT": str(root / "out"), "SNAPSHOT_S": "1", "LIMIT_S": "120"}


def _ablations(root: Path, env: dict) -> str:
    proc = subprocess.run(["bash", "experiments/ablations.sh"], cwd=root, capture_output=True,
                          text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_ablations_return_the_compile_cache_and_unpack_a_carried_one(tmp_path):
    first = tmp_path / "first"
    env = _stub_machine(first, cache_bytes=4096)
    _ablations(first, env)
    with tarfile.open(first / "out" / "jax_cache_critic.tgz") as packed:
        (entry,) = [m for m in packed.getnames() if m.startswith("jax_cache/jit_step-")]
    assert (first / "runs" / "cache_before.txt").read_text() == ""  # it started empty
    # A fresh machine given the returned cache as runs/jax_cache_critic.tgz starts with it.
    second = tmp_path / "second"
    env = _stub_machine(second, cache_bytes=4096)
    (second / "runs").mkdir()
    shutil.copy(first / "out" / "jax_cache_critic.tgz", second / "runs" / "jax_cache_critic.tgz")
    assert "critic compile cache unpacked: 1 files" in _ablations(second, env)
    assert (second / "runs" / "cache_before.txt").read_text().split() == [Path(entry).name]
    with tarfile.open(second / "out" / "jax_cache_critic.tgz") as packed:
        assert sum(m.startswith("jax_cache/jit_step-") for m in packed.getnames()) == 2


def test_ablations_keep_a_compile_cache_too_large_to_return(tmp_path):
    env = _stub_machine(tmp_path, cache_bytes=17 * 1024 * 1024)  # random: gzip cannot shrink it
    assert "too large to return" in _ablations(tmp_path, env)
    assert not (tmp_path / "out" / "jax_cache_critic.tgz").exists()
    assert not list((tmp_path / "out").glob("*.part"))


def test_ablations_drain_the_sweep_in_flight_and_start_no_other(tmp_path):
    """DRAIN_AT_S: the sweep running then is told by its drain file (multilift.ablation.drain)
    and the next ablation's sweep is not started. The drain comes 4 s in: a first sweep that
    started later than that (a loaded machine) would itself be drained before it ran."""
    env = _stub_machine(tmp_path, cache_bytes=16)
    (tmp_path / "bin" / "python3").write_text(  # a sweep that waits for its drain file
        "#!/bin/sh\n"
        'case "$*" in *multilift.run*)\n'
        '  a=$(echo "$*" | sed -n "s/.*+ablation=\\([a-z_]*\\).*/\\1/p")\n'
        '  for i in $(seq 600); do\n'
        '    [ -e "runs/ablations/$a/drain" ] && { echo "$a" >> runs/drained.txt; break; }\n'
        "    sleep 0.1\n"
        "  done;;\n"
        "esac\n")
    out = _ablations(tmp_path, {**env, "ABLATIONS": "critic history", "DRAIN_AT_S": "4"})
    assert (tmp_path / "runs" / "drained.txt").read_text().split() == ["critic"]
    assert "[ablations] drain: the programs in flight finish, none starts" in out
    assert "[ablations] drained before history" in out


def test_ablations_skip_a_final_report_that_the_last_snapshot_made(tmp_path):
    """The snapshot after a cell finished already reported it: the command's end packs the
    cache but builds no second report (session 34's ran past the call's 600 s). A cell that
    finishes after the last snapshot's report began is reported at the end."""
    env = _stub_machine(tmp_path, cache_bytes=16)
    python3 = tmp_path / "bin" / "python3"
    python3.write_text(python3.read_text().replace("esac\n", "").rstrip("\n").rstrip(";") + (
        ";\n  sleep ${SWEEP_S:-4};;\n"
        "*multilift.report*)\n"
        "  mkdir -p reports/critic && echo report >> runs/reports.txt;;\n"
        "esac\n"))
    out = _ablations(tmp_path, env)  # the sweep's cell is done 4 s before its end
    assert (tmp_path / "runs" / "reports.txt").read_text().split() == ["report"]
    assert "the last snapshot holds every finished cell" in out
    assert (tmp_path / "out" / "ablations.tar").exists()
    assert (tmp_path / "out" / "jax_cache_critic.tgz").exists()
    # No snapshot before the end (SNAPSHOT_S longer than the command): the end reports.
    (tmp_path / "runs" / "reports.txt").unlink()
    shutil.rmtree(tmp_path / "out")
    out = _ablations(tmp_path, {**env, "SNAPSHOT_S": "600", "SWEEP_S": "0"})
    assert (tmp_path / "runs" / "reports.txt").read_text().split() == ["report"]
    assert "the last snapshot holds" not in out
