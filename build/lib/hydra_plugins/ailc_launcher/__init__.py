"""ailc's Hydra launcher: ``hydra/launcher=ailc`` (the default of ``ailc run -m``)."""
