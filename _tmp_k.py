import numpy as np
from cfcore.scene import *
from cfcore.properties import Property, make_material
from cfcore.newton import solve_steady_nonlinear
from mps import discretise
from verification.exact.kirchhoff import kirchhoff_exp
k0, b, S, L, T0, TL = 1.0, 0.5, 4.0, 1.0, 0.0, 1.0
mat = make_material(Property.parse(f"{k0}*exp({b}*T)", "k"), 1.0, 1.0, 0.0, 1.0, 0.0)
for form in ["pairwise"]:
  errs=[]; hs=[]
  for n in [10,20,40,80]:
    sc = Scene("kb","k",mat,Domain("interval",size=(L,)),boundaries=(Boundary("left","temperature",T0),Boundary("right","temperature",TL)),
       sources=(Source("uniform", S, (0.5,)),), time=TimeSettings(1.0,0.1,steady=True),
       discretization=DiscretizationChoice(resolution=n, formulation=form))
    d = discretise(sc)
    u = solve_steady_nonlinear(d.system, d.initial_T)
    e = np.abs(u - kirchhoff_exp(d.points[:,0],k0,b,S,L,T0,TL)).max(); errs.append(e); hs.append(L/n)
  print(errs, np.polyfit(np.log(hs), np.log(errs),1)[0])
