"""The paper's figures, cases, claims and reproduction report (Hou et al. 2024).

- :mod:`~pipsym.pip.paper.figures`: the registry (one entry per figure) and :func:`make`;
- :mod:`~pipsym.pip.paper.sweeps`, :mod:`~pipsym.pip.paper.sweep_plots`: the sweep figures;
- :mod:`~pipsym.pip.paper.cases`: the single-run figures;
- :mod:`~pipsym.pip.paper.claims`: claims C1-C8 measured on the sweeps;
- :mod:`~pipsym.pip.paper.reproduce`: every figure and ``report.md``.
"""
