# Validation cases of the resolved-particle (immersed-boundary) coupling, issue 5.
# Heavier cases run from `bridgelb validate NAME` only (docs/validation/ibm.md).
bridgelb_add_validation(sphere-array-drag TIMEOUT 120)
bridgelb_add_validation(momentum-balance TIMEOUT 120)
