"""Subject-specific parameters (thesis chapter 6, Appendices 2-6).

One layer per module:

- ``measurements``  read and check a Yeadon (1990) measurement file
- ``yeadon_bridge`` build the ``yeadon`` Human and combine its solids into the 14 planar segments
- ``body_fat``      body fat percentage from the six Yuhasz skinfolds
- ``wobbling``      rigid/wobbling split of shanks, thighs and trunk (section 6.1.1, Appendix 4)
- ``trunk_head``    rigid trunk + head combination (section 6.1.2, Appendix 5)
- ``segments``      the whole inertia pipeline: measurements -> bowler-file fragment
- ``torque_surface`` the nine-parameter maximal voluntary torque surface (eqs 6.1-6.5)
- ``dynamometer``   read and check isovelocity dynamometer data, crank-to-joint conversion
- ``fit``           fit the torque surface by simulated annealing (weighted RMS)
- ``sec``           series elastic component stiffness from muscle architecture (eqs 6.6-6.9)
- ``assemble``      a complete bowler file from the pieces above
"""
