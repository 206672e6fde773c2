hydra:
  run:
    dir: runs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: multirun/tune/${hydra.sweeper.study_name}
    subdir: trial_${hydra.job.num}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra_plugins.multilift_optuna_sweeper.OptunaSweeper
    _recursive_: false
    study_name: reward_weights
    storage: null
    n_trials: 12
    timeout_s: 470
    heartbeat_s: 60
    sampler:
      _target_: optuna.samplers.TPESampler
      seed: 0
      multivariate: true
    pruner: null
    pruning:
      metric: episode/length
      direction: maximize
    objective:
      scenario: random_goals
      eval: gazebo_like
      repetitions: 8
      seed: 0
      metrics:
        eval/pos_rmse_m: minimize
        eval/att_rmse_deg: minimize
        eval/crashed: minimize
      weights:
        eval/pos_rmse_m: 1.0
        eval/att_rmse_deg: 0.0333
        eval/crashed: 2.0
    compilation_cache: ${hydra.sweep.dir}/jax_cache
    params:
      reward.pos_scale:
        low: 0.5
        high: 4.5
        log: true
      reward.pos_sharpness:
        low: 0.5
        high: 4.5
        log: true
      reward.ori_scale:
        low: 0.5
        high: 4.5
        log: true
      reward.ori_sharpness:
        low: 0.5
        high: 4.5
        log: true
      reward.down_scale:
        low: 0.05
        high: 2.0
        log: true
      reward.down_sharpness:
        low: 0.5
        high: 10.0
        log: true
      reward.act_scale:
        low: 0.05
        high: 2.0
        log: true
      reward.br_scale:
        low: 0.05
        high: 2.0
        log: true
      reward.thrust_scale:
        low: 0.05
        high: 2.0
        log: true
    enqueue:
    - reward.pos_scale: 1.5
      reward.pos_sharpness: 1.5
      reward.ori_scale: 1.5
      reward.ori_sharpness: 1.5
      reward.down_scale: 0.5
      reward.down_sharpness: 3.0
      reward.act_scale: 0.5
      reward.br_scale: 0.5
      reward.thrust_scale: 0.5
  help:
    app_name: ${hydra.job.name}
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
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
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.sweeper.objective.repetitions=8
    - hydra.sweeper.n_trials=12
    - hydra.sweeper.timeout_s=470
    - hydra.mode=MULTIRUN
    task:
    - +tune=reward_weights
    - train=paper
    - train.total_env_steps=13107200
    - train.checkpoint_every=25
    - train.checkpoint_keep=1
    - evaluation.episodes=32
    - reward.pos_scale=1.5
    - reward.pos_sharpness=1.5
    - reward.ori_scale=1.5
    - reward.ori_sharpness=1.5
    - reward.down_scale=0.5
    - reward.down_sharpness=3.0
    - reward.act_scale=0.5
    - reward.br_scale=0.5
    - reward.thrust_scale=0.5
  job:
    name: run
    chdir: false
    override_dirname: +tune=reward_weights,evaluation.episodes=32,reward.act_scale=0.5,reward.br_scale=0.5,reward.down_scale=0.5,reward.down_sharpness=3.0,reward.ori_scale=1.5,reward.ori_sharpness=1.5,reward.pos_scale=1.5,reward.pos_sharpness=1.5,reward.thrust_scale=0.5,train.checkpoint_every=25,train.checkpoint_keep=1,train.total_env_steps=13107200,train=paper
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
    output_dir: /work/main/multirun/tune/reward_weights/trial_0
    choices:
      tune: reward_weights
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
      hydra/sweeper: optuna
      hydra/launcher: basic
      hydra/output: default
  verbose: false
