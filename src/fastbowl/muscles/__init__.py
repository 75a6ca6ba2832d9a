"""Muscle models of the torque-driven bowler as numba kernels (thesis sections 4.6, 6.2, 6.3).

One module per component: torque_surface (9-parameter T_MVC), sec (series elastic / contractile
solve), activation (quintic ramp profiles, Table 8.1 bounds), passive (Riener & Edrich, MTP spring,
elbow eq 6.17), model (the assembly ``joint_torques`` the simulator calls), pack (bowler-file
builders). docs/torque-model.md describes conventions, signs and the file schema.
"""
