"""Performance data: C3D import, sagittal kinematics, key instants, splines, filtered forces, Fourier fits.

One layer per module:

- ``c3d_read``    read a C3D with ezc3d and check it against its header
- ``forceplates`` FORCE_PLATFORM types 2 and 4 → ground reaction force in lab axes
- ``info``        the ``fastbowl c3d-info`` summary
- ``labelmap``    model point ← marker / joint-centre labels (user-overridable TOML)
- ``axes``        lab axes → model axes (x = run-up direction, y = up) and sagittal projection
- ``angles``      segment angles, Autolev q-values, the thesis's anatomical joint angles
- ``instants``    front foot contact, ball release, ball release velocity
- ``splines``     quintic smoothing splines with error-variance smoothing (section 5.6.1)
- ``filters``     Welch cut-off and zero-lag Butterworth filtering of forces (section 5.6.4)
- ``com``         whole-body centre of mass from the bowler's segment parameters
- ``fourier``     third-order Fourier series against trunk angle (sections 5.6.2–5.6.3)
- ``folder``      the performance folder (docs/performance-format.md): write and read
- ``pipeline``    ``fastbowl process``: all of the above for one trial
- ``synth``       write a synthetic C3D trial from a fastbowl simulation
"""
