"""Reproduction of the paper's published results (Nader et al., CGF 2016): one module per result.

``python -m validation`` runs them all and writes ``docs/validation.md``; ``tests/python/test_paper.py``
pins the reproduced figures.
"""
