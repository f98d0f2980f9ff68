# Checkpoint and restart (docs/user-guide.md, "Checkpoints and restart"). Label "checkpoint".
set(CKPT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint)
set(CKPT_WORK ${CMAKE_CURRENT_BINARY_DIR}/checkpoint_runs)

# One restart-bitwise test per thread count (1, 2): LENGTH_KEY = FULL straight against HALF +
# restart + HALF, checkpoints every EVERY steps; MID and FINAL are the zero-padded step numbers
# of the middle and last checkpoint files; CSV is the monitor file that must match too.
function(bridgelb_restart_bitwise_test kind case name length_key full half every mid final csv)
  foreach(threads 1 2)
    set(test checkpoint.restart_bitwise_${kind}_${threads}t)
    add_test(NAME ${test}
             COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DCASE=${CKPT_DIR}/${case}
                     -DNAME=${name} -DWORKDIR=${CKPT_WORK}/bitwise_${kind}_${threads}t
                     -DLENGTH_KEY=${length_key} -DFULL=${full} -DHALF=${half} -DEVERY=${every}
                     -DMID_STEP=${mid} -DFINAL_STEP=${final} -DTHREADS=${threads} -DCSV=${csv}
                     -P ${CKPT_DIR}/restart_bitwise.cmake)
    set_tests_properties(${test} PROPERTIES LABELS checkpoint TIMEOUT 120)
  endforeach()
endfunction()

# Fluid mode with a power-law mud (the per-cell ω field is part of the state): 60 steps.
bridgelb_restart_bitwise_test(fluid powerlaw_slot.toml powerlaw_slot simulation.steps 60 30 30
                              0000000030 0000000060 powerlaw_slot_flux.csv)
# The same with FP32 storage (lattice.precision = "single": the checkpoint holds the stored
# deviations fᵢ − wᵢ as float32), one and two threads.
foreach(threads 1 2)
  add_test(NAME checkpoint.restart_bitwise_fluid_single_${threads}t
           COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DCASE=${CKPT_DIR}/powerlaw_slot.toml
                   -DNAME=powerlaw_slot -DWORKDIR=${CKPT_WORK}/bitwise_fluid_single_${threads}t
                   -DLENGTH_KEY=simulation.steps -DFULL=60 -DHALF=30 -DEVERY=30 -DMID_STEP=0000000030
                   -DFINAL_STEP=0000000060 -DTHREADS=${threads} -DCSV=powerlaw_slot_flux.csv -DPRECISION=single
                   -P ${CKPT_DIR}/restart_bitwise.cmake)
  set_tests_properties(checkpoint.restart_bitwise_fluid_single_${threads}t PROPERTIES LABELS checkpoint TIMEOUT 120)
endforeach()
# Fluid mode with the mud's temperature (the thermal lattice's populations and parity): 60 steps.
bridgelb_restart_bitwise_test(thermal thermal_slot.toml thermal_slot simulation.steps 60 30 30
                              0000000030 0000000060 thermal_slot_flux.csv)
# Dry DEM mode (contact history, expansion, injector RNG): 4 ms against 2 ms + 2 ms (dt = 1 µs).
bridgelb_restart_bitwise_test(dem dem_box.toml dem_box dem.end_time 4e-3 2e-3 1000
                              0000002000 0000004000 dem_box-dem.csv)
# Resolved coupling (fluid + IB memory + grain + loop state): 4 steps.
bridgelb_restart_bitwise_test(resolved coupled_settling.toml coupled_settling simulation.steps 4 2 2
                              0000000002 0000000004 coupled_settling_loss.csv)
# Resolved coupling with the lubrication loads acting (the quickstart's pill: ~3 pair gaps below
# h_c at each DEM substep of its first 200 steps), to check that the per-step candidate lists restart
# exactly: 200 steps against 100 + 100, two threads only (≈ 12 s).
add_test(NAME checkpoint.restart_bitwise_lubrication_2t
         COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DCASE=${CMAKE_SOURCE_DIR}/cases/quickstart.toml
                 -DNAME=quickstart -DWORKDIR=${CKPT_WORK}/bitwise_lubrication_2t
                 -DLENGTH_KEY=simulation.end_time -DFULL=0.00833333 -DHALF=0.004166665 -DEVERY=100
                 -DMID_STEP=0000000100 -DFINAL_STEP=0000000200 -DTHREADS=2 -DCSV=quickstart_loss.csv
                 -P ${CKPT_DIR}/restart_bitwise.cmake)
set_tests_properties(checkpoint.restart_bitwise_lubrication_2t PROPERTIES LABELS checkpoint TIMEOUT 300)
# Unresolved coupling (porous fluid, local viscosity, contact-force memory, grains with contact
# history, injector RNG, loop state): 20 steps.
bridgelb_restart_bitwise_test(unresolved unresolved_box.toml unresolved_box simulation.steps 20 10 10
                              0000000010 0000000020 unresolved_box_loss.csv)

# SIGKILL mid-run, then resume; SIGTERM writes a checkpoint and exits 143.
# Comparing checkpoints within a tolerance (bridgelb checkpoint compare --tolerance/--part).
add_test(NAME checkpoint.compare_tolerance
         COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DCASE=${CKPT_DIR}/coupled_settling.toml
                 -DWORKDIR=${CKPT_WORK}/compare_tolerance -P ${CKPT_DIR}/compare_tolerance.cmake)
set_tests_properties(checkpoint.compare_tolerance PROPERTIES LABELS checkpoint TIMEOUT 120)

add_test(NAME checkpoint.kill_resume
         COMMAND bash ${CKPT_DIR}/kill_resume.sh $<TARGET_FILE:bridgelb> ${CKPT_DIR}/powerlaw_slot.toml ${CKPT_WORK}/kill)
set_tests_properties(checkpoint.kill_resume PROPERTIES LABELS checkpoint TIMEOUT 300)

# Files the restart bad cases (tests/bad_cases/restart_*.toml) restart from.
add_test(NAME checkpoint.files
         COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DCASE=${CKPT_DIR}/powerlaw_slot.toml
                 -DDIR=${CMAKE_CURRENT_BINARY_DIR}/checkpoint_files -P ${CKPT_DIR}/make_files.cmake)
set_tests_properties(checkpoint.files PROPERTIES LABELS checkpoint FIXTURES_SETUP checkpoint_files)
foreach(c restart_other_case restart_truncated restart_not_hdf5)
  if(TEST badinput.${c})
    set_tests_properties(badinput.${c} PROPERTIES FIXTURES_REQUIRED checkpoint_files)
  endif()
endforeach()
