"""cf-heat core: scenes, materials, the C/F system and the GS4 integrator shared by the solvers."""
