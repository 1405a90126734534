"""The closed-loop benchmark: seeded scene suites, per-episode metrics, parallel sweeps, tables.

- :mod:`~maapf_mj.bench.generate` — the feasibility gate and the ``random`` suite;
  :mod:`~maapf_mj.bench.barn`, :mod:`~maapf_mj.bench.crowd` — the suites from real data;
  :mod:`~maapf_mj.bench.suites` — the registry.
- :mod:`~maapf_mj.bench.metrics` — per-episode metrics from an episode observer.
- :mod:`~maapf_mj.bench.stats` — Wilson and t intervals, the BARN score.
- :mod:`~maapf_mj.bench.sweep` — episodes, executors (process pool, Ray, serial), the JSONL log.
- :mod:`~maapf_mj.bench.report` — aggregates, markdown/CSV tables, bar charts.
"""
