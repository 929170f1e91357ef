"""beetdem.experiments — virtual bench tests as plain functions of frozen parameters.

common  orientation perturbation, lowest points, declared phases, stop rules, replicate stats
drop    drop-rebound on a steel plate (Section 2.2.1, Table 2)
slide   tilting-plate sliding of the bonded pair (Section 2.2.1, Table 3)
roll    incline rolling onto a horizontal plate (Section 2.2.1, Table 4)

Each module has ``<Name>Params`` (SI, paper defaults), ``build_scene(params)``,
``phases(...)``, ``run_<name>(params) -> <Name>Result``, ``replicate_params`` and
``run_<name>_replicates``.
"""
