hydra:
  run:
    dir: runs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: /tmp/ts/team_size
    subdir: ${hydra.job.override_dirname},seed=${seed}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params:
      team: n3,n4,n5,n6
  help:
    app_name: multilift.run
    header: 'python -m multilift.run [group=option ...] [key=value ...]: train MAPPO,
      evaluate on

      held-out goals, write a run folder (runs/<date>/<time>/). `-m +ablation=<name>`
      runs an

      ablation sweep, `-m +tune=<study>` an Optuna study; `controller`, `eval` and
      `scenario`

      are the groups of `python -m multilift.eval` (see its --help). Documentation:
      docs/usage.md.

      '
    footer: 'Show the composed config without running: python -m multilift.run [overrides]
      --cfg job'
    template: '${hydra.help.header}

      == Configuration groups ==

      Compose your configuration from those groups (group=option)


      $APP_CONFIG_GROUPS


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      ${hydra.help.footer}

      '
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks:
    fresh_run_folder:
      _target_: multilift.run_guard.FreshRunFolder
    ablation_status:
      _target_: multilift.ablation.status.SweepStatus
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.sweep.dir=/tmp/ts/team_size
    task:
    - team=n3
    - +ablation=team_size
    - ablation.seeds=3
    - ablation.budget_env_steps=201326592
    - ablation.retry_failed=False
    - ablation.video=False
    - train.critic_samples=per_state
    - train.network_dtype=bfloat16
  job:
    name: run
    chdir: false
    override_dirname: team=n3,train.critic_samples=per_state,train.network_dtype=bfloat16
    id: '0'
    num: 0
    config_name: config
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys:
        - seed
        - resume
        - ablation
        - train
        - ablation.seeds
        - ablation.seeds_per_program
        - ablation.budget_env_steps
        - ablation.repetitions
        - ablation.eval_seed
        - ablation.scenario_duration_s
        - ablation.retry_failed
        - ablation.video
        - ablation.compilation_cache
        - ablation.reuse_from
        - train.total_env_steps
        - train.checkpoint_every
        - train.checkpoint_keep
        - train.log_every
        - train.microbatches
        - train.wandb
        - train.wandb_project
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/main
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/main/conf
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: /tmp/ts/team_size/team=n3,train.critic_samples=per_state,train.network_dtype=bfloat16,seed=0
    choices:
      ablation: team_size
      sampling: default
      termination: default
      reward: default
      train: paper
      critic: centralized
      observation: partial
      action_space: accbr
      team: n3
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
