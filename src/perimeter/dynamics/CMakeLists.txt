# perimeter_dynamics: written by the dynamics work (issue 3)
