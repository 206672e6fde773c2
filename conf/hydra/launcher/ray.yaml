# hydra/launcher=ray without the plugin installed: the same keys as hydra-ray-launcher's own
# RayLauncherConf (1.2.2), so the sweep config composes here and runs where
# `pip install -e ".[ray]"` brought the plugin (and Ray itself, too heavy for the dev extra).
_target_: hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher
ray:
  init:
    address: null   # null: start a local Ray; "auto" or host:port joins a running cluster
  remote: {}        # ray.remote options per job, e.g. {num_gpus: 1}
