"""A job's config: composing it with Hydra and refusing a bad key before anything runs
(:mod:`.jobs`), and the checks of its values (:mod:`.checks`).
"""
