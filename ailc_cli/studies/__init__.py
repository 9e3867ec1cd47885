"""Studies made of many runs: the book's experiments (:mod:`.book`, :mod:`.catalogue`,
:mod:`.claims`), ``ailc compare`` and ``ailc tune``.
"""
