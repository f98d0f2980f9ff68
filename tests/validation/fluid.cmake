# Validation cases of the lattice-Boltzmann fluid (src/validation/fluid_*.cpp).
bridgelb_add_validation(poiseuille-slit TIMEOUT 120)
