"""ailc's Hydra sweeper: ``hydra/sweeper=ailc`` (the default of ``ailc run -m``)."""
