# Validation cases of the resolved-particle (immersed-boundary) coupling, issue 5.
# sphere-array-drag (9 steady runs, minutes) runs from `bridgelb validate sphere-array-drag`
# only; see docs/validation/ibm.md.
bridgelb_add_validation(marker-slip TIMEOUT 120)
bridgelb_add_validation(momentum-balance TIMEOUT 120)
