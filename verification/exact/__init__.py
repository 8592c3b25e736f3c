"""Analytic reference solutions for the C/F scenes (docs/references.md), numpy/scipy/mpmath/sympy.

Modules (import the one you need; dpl pulls in mpmath, mms pulls in sympy):

    erf               semi_infinite_step(_flux), bar_step(_flux)         Fourier wall step
    hyperbolic        theta_bh, phi_bh, theta_slab, phi_slab, cattaneo_step_bar  (F_T = 0)
    cf_series         mode_response, cf_slab_step                        C/F slab, any F_T
    dpl               laplace_theta, theta, flux, dpl_slab_step          de Hoog inversion
    pulse             infinite_pulse, plane_pulse, initial_profile       Fourier plane pulse
    flux_bar          cattaneo_flux_bar, surface_jump                    Glass-Tamma flux bar
    steady            steady_generation(_flux)                           1D generation
    laplace           laplace_square, laplace_square_series              unit-square Laplace
    square_transient  square_step                                        square-case-a/b
    moving            PiecewiseLinearPath, moving_gaussian, rosenthal    moving Gaussian source
    truncated         truncated_gaussian, disc_centred                   eq. (156) source
    mms               ManufacturedSolution, default_solution             manufactured forcing
    kirchhoff         kirchhoff_exp(_flux)                               steady k(T) bar
    mms_variable      VariableMMS                                        k(T), c(T) forcing

Every function takes point/x arrays, a time and parameters and returns arrays; 1D bar
references return Field(T, q) with q the total heat flux.
"""
