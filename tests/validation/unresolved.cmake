# Validation cases of the unresolved (drag-based CFD-DEM) mode; each fits CI (≤ ~60 s on 2 cores, Release).
bridgelb_add_validation(difelice-chi TIMEOUT 30)
