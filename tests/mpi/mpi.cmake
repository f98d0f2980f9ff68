# MPI domain decomposition of the fluid (label "mpi"; docs/user-guide.md, "Running on several
# ranks"): each case's final populations on 2 and 4 ranks, with the automatic grid and with
# given ones, must be bitwise those of one rank (tests/mpi/compare_ranks.cmake). Registered
# only when the build has MPI and mpiexec is found; not part of the ASan build (label unit).
if(NOT BRIDGELB_MPI OR NOT MPIEXEC_EXECUTABLE)
  return()
endif()
set(MPI_DIR ${CMAKE_CURRENT_SOURCE_DIR}/mpi)
set(MPI_WORK ${CMAKE_CURRENT_BINARY_DIR}/mpi_runs)
# CONFIGS: "NP" automatic grid, "NP:AxBxC" a given one. PROCESSORS: the most ranks of a config.
function(bridgelb_mpi_test name case configs)
  cmake_parse_arguments(M "" "" "SETS" ${ARGN})
  string(REPLACE ";" "\;" sets "${M_SETS}")
  add_test(NAME mpi.${name}
           COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DCASE=${case}
                   -DNAME=${name} "-DCONFIGS=${configs}" "-DSETS=${sets}" -DWORKDIR=${MPI_WORK}/${name}
                   -P ${MPI_DIR}/compare_ranks.cmake)
  # One OpenMP thread per rank; Open MPI's shared-memory transport without the single-copy
  # mechanism (unavailable in containers without ptrace rights between processes).
  set_tests_properties(mpi.${name} PROPERTIES LABELS mpi TIMEOUT 300 PROCESSORS 2
    ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
endfunction()

# Plane Poiseuille: pressure faces along x, periodic y (one rank spans it, or a seam between
# two), slot walls along z; splits along each axis and an edge-sharing 2×2.
bridgelb_mpi_test(poiseuille ${MPI_DIR}/poiseuille.toml "2;4;2:2x1x1;2:1x2x1;2:1x1x2;4:2x2x1;4:1x2x2")
# Pipe: round Bouzidi wall, periodic x split into a seam between ranks.
bridgelb_mpi_test(pipe ${MPI_DIR}/pipe.toml "2;4;2:2x1x1;4:2x2x1;4:1x2x2")
# Developed velocity profile on the inlet face, split across y and z.
bridgelb_mpi_test(pipe_profile ${MPI_DIR}/pipe_profile.toml "2;4;4:1x2x2;2:2x1x1")
# Power-law mud (local viscosity per cell).
bridgelb_mpi_test(powerlaw ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint/powerlaw_slot.toml "2;4;4:2x2x1"
                  SETS checkpoint.every_steps=0 simulation.name=powerlaw)
# The wellbore (cases/fluid/slot_flow.toml: pipe and fracture, Bouzidi walls, three pressure
# faces), 20 steps.
bridgelb_mpi_test(wellbore ${CMAKE_SOURCE_DIR}/cases/fluid/slot_flow.toml "2;4;4:2x1x2;2:2x1x1"
                  SETS simulation.end_time=0 simulation.steps=20 output.vtk=false simulation.name=wellbore)
# The quickstart's lattice in fluid mode (the wellbore crop, power-law mud), 10 steps.
bridgelb_mpi_test(quickstart_fluid ${CMAKE_SOURCE_DIR}/cases/quickstart.toml "2;4"
                  SETS simulation.mode=fluid simulation.end_time=0 simulation.steps=10 output.vtk=false
                       simulation.name=quickstart_fluid)

# FP32 storage (lattice.precision = "single"): the stored floats cross the faces as they are
# stored, so the populations are bitwise those of one FP32 rank too.
bridgelb_mpi_test(poiseuille_single ${MPI_DIR}/poiseuille.toml "2;4;2:1x2x1;4:2x2x1"
                  SETS lattice.precision=single simulation.name=poiseuille_single)
bridgelb_mpi_test(pipe_single ${MPI_DIR}/pipe.toml "2;4;4:1x2x2" SETS lattice.precision=single simulation.name=pipe_single)
bridgelb_mpi_test(wellbore_single ${CMAKE_SOURCE_DIR}/cases/fluid/slot_flow.toml "2;4;4:2x1x2"
                  SETS lattice.precision=single simulation.end_time=0 simulation.steps=20 output.vtk=false
                       simulation.name=wellbore_single)
# The mud's temperature ([thermal]): its D3Q7 populations exchanged as the fluid's, bitwise one
# rank's too (compare_ranks.cmake compares the thermal digest where the summary has one). The
# hot-walled power-law slot (periodic y, walls along z, pressure faces along x) cut along
# each axis, and the wellbore with its fracture faces hotter than the pipe wall (ghost solid
# cells across a face take the wall temperature of their row).
bridgelb_mpi_test(thermal_slot ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint/thermal_slot.toml
                  "2;4;2:2x1x1;2:1x2x1;2:1x1x2;4:2x2x1;4:1x2x2" SETS checkpoint.every_steps=0)
bridgelb_mpi_test(thermal_wellbore ${CMAKE_SOURCE_DIR}/cases/fluid/slot_flow.toml "2;4;2:1x2x1;4:2x2x1"
                  SETS simulation.end_time=0 simulation.steps=20 output.vtk=false simulation.name=thermal_wellbore
                       thermal.enabled=true thermal.conductivity=40 thermal.heat_capacity=1000
                       thermal.initial_temperature=300 thermal.wall_temperature=350
                       thermal.fracture_temperature=420)

# Checkpoints hold the whole lattice per cell, so a run restarts on any rank count: a chain
# 1 → 2 → 4 → 1 ranks must end bitwise where one straight run on one rank ends, with the
# checkpoints at odd and even step counts (the AA parity): the power-law slot (ω per cell) and
# the wellbore (Bouzidi walls, three pressure faces, halo edges).
# Options: STAGES (default 1;2;4;1; "NP:AxBxC" a rank grid), RUN_NAME (simulation.name, default
# the test's name), AGAIN (a stage run twice, its checkpoints compared), LENGTH_KEY and
# LENGTH_SUFFIX (the dry DEM's run length is a time), DIGEST (summary digests, default
# populations_digest), SUMMARY_KEYS (summary entries that must agree too), SETS.
function(bridgelb_mpi_restart_test name case every)
  cmake_parse_arguments(M "" "RUN_NAME;AGAIN;LENGTH_KEY;LENGTH_SUFFIX" "SETS;STAGES;DIGEST;SUMMARY_KEYS" ${ARGN})
  if(NOT M_STAGES)
    set(M_STAGES 1 2 4 1)
  endif()
  if(NOT M_RUN_NAME)
    set(M_RUN_NAME ${name})
  endif()
  set(opt)
  foreach(o AGAIN LENGTH_KEY LENGTH_SUFFIX)
    if(DEFINED M_${o})
      list(APPEND opt -D${o}=${M_${o}})
    endif()
  endforeach()
  foreach(o SETS STAGES DIGEST SUMMARY_KEYS)
    string(REPLACE ";" "\;" v "${M_${o}}")
    list(APPEND opt "-D${o}=${v}")
  endforeach()
  add_test(NAME mpi.restart_${name}
           COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DCASE=${case}
                   -DNAME=${M_RUN_NAME} -DEVERY=${every} ${opt}
                   -DWORKDIR=${MPI_WORK}/restart_${name} -P ${MPI_DIR}/restart_chain.cmake)
  set_tests_properties(mpi.restart_${name} PROPERTIES LABELS mpi TIMEOUT 300 PROCESSORS 2
    ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
endfunction()
bridgelb_mpi_restart_test(powerlaw_slot ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint/powerlaw_slot.toml 15)
bridgelb_mpi_restart_test(wellbore ${CMAKE_SOURCE_DIR}/cases/fluid/slot_flow.toml 5
                          SETS simulation.end_time=0 output.vtk=false simulation.name=wellbore)
# FP32 storage: the checkpoint's stored floats gathered and restored the same way.
bridgelb_mpi_restart_test(powerlaw_slot_single ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint/powerlaw_slot.toml 15
                          SETS lattice.precision=single simulation.name=powerlaw_slot_single)
# The thermal lattice's populations per cell restart the same way (its digest compared too).
bridgelb_mpi_restart_test(thermal_slot ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint/thermal_slot.toml 15)

# The dry DEM on several ranks (docs/validation.md, "MPI"): the 200-grain settling box of the
# checkpoint tests without its injector (4 000 steps, Hertz, history, CDT rolling, sJKR cohesion
# from the activation at 0.5 ms, expanding grains) on 2 and 4 ranks with the automatic grid and
# 2×2×1. Gates: grain counts bitwise; every grain within 1e-10 m of one rank's through 0.6 ms
# (measured: bitwise through 0.5 ms; at 0.6 ms 5.4e-18 m on 2 ranks, 6.5e-12 m on 4: the force
# sums of grains with three or more contacts are added in another order once cohesion and
# growth set in, and the granular dynamics amplifies that); the 2-rank run twice bitwise.
add_test(NAME mpi.dem_box
         COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                 -DCASE=${CMAKE_CURRENT_SOURCE_DIR}/checkpoint/dem_box.toml -DNAME=dem_box -DCONFIGS=2,4,4:2x2x1
                 -DMAX_DX=1e-10 -DUNTIL=6e-4 -DTOOLS=${CMAKE_SOURCE_DIR}/tools
                 -DSETS=dem.inject.enabled=false,checkpoint.every_steps=0,dem.output_interval=1e-4
                 -DWORKDIR=${MPI_WORK}/dem_box -P ${MPI_DIR}/dem_ranks.cmake)
set_tests_properties(mpi.dem_box PROPERTIES LABELS mpi TIMEOUT 300 PROCESSORS 2
  ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")

# The dry DEM restarts on any rank count (docs/validation.md, "MPI"): 40 grains of the box above
# thrown along the floor (sliding and rolling wall contacts, a few pair collisions: springs held
# across every restart), stopped and restarted 1 -> 2 (2x1x1) -> 4 (2x2x1) -> 1 ranks, 100 steps a
# stage, end with the grains' digest (x, v, ω of every grain, bit for bit) of one straight
# 400-step run on one rank. A checkpoint on several ranks holds the grains gathered in id order
# with their springs and forces; the 2-rank stage run twice writes bitwise the same checkpoint.
# (Measured: a chain that loses the springs, or re-evaluates the forces on restart, fails.)
bridgelb_mpi_restart_test(dem_box ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint/dem_box.toml 100
  STAGES 1 2:2x1x1 4:2x2x1 1 LENGTH_KEY dem.end_time LENGTH_SUFFIX e-6 DIGEST grains_digest AGAIN 1
  SETS dem.inject.enabled=false dem.output_interval=1e-4 dem.insert.count=40
       "dem.insert.region_min=[0.3e-3,0.3e-3,0.0]" "dem.insert.region_max=[5.7e-3,5.7e-3,1.0e-3]"
       "dem.insert.velocity=[0.5,0.2,-0.5]")

# Injection on several ranks (docs/validation.md, "MPI"): a pour of 1529 grains through an inlet
# that straddles the cuts (tests/mpi/dem_pour_inject.toml, 30 000 steps) on 2 (2x1x1) and 4
# (2x2x1) ranks. Every rank draws the same tries; whether one is blocked by a grain already
# there is or-reduced over the ranks. Gates: the grain count of every frame bitwise one rank's
# (the same accept/reject decisions throughout); positions within 1e-12 m through 22 ms
# (measured: bitwise through 21 ms, the falling stream; 4.5e-16 m at 22 ms as the pile's first
# contacts sum in another order, then the pile's dynamics amplifies that: 3e-7 m at 23 ms, a
# grain's size by 30 ms); the 2-rank run twice bitwise.
add_test(NAME mpi.dem_pour_inject
         COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                 -DCASE=${MPI_DIR}/dem_pour_inject.toml -DNAME=dem_pour_inject -DCONFIGS=2:2x1x1,4:2x2x1
                 -DMAX_DX=1e-12 -DUNTIL=0.022 -DTOOLS=${CMAKE_SOURCE_DIR}/tools
                 -DWORKDIR=${MPI_WORK}/dem_pour_inject -P ${MPI_DIR}/dem_ranks.cmake)
set_tests_properties(mpi.dem_pour_inject PROPERTIES LABELS mpi TIMEOUT 300 PROCESSORS 2
  ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")

# The pour restarted 1 -> 2 (2x1x1) -> 4 (2x2x1) -> 1 ranks, 5000 steps a stage (the falling
# stream, before the pile): the injector's random stream and bookkeeping cross every restart, and
# the chain ends with the grains' digest of one straight 20 000-step run on one rank.
bridgelb_mpi_restart_test(dem_pour_inject ${MPI_DIR}/dem_pour_inject.toml 5000
  STAGES 1 2:2x1x1 4:2x2x1 1 LENGTH_KEY dem.end_time LENGTH_SUFFIX e-6 DIGEST grains_digest AGAIN 1
  SETS dem.output_interval=5e-3)

# A refusal on ranks: `bridgelb run CASE ARGS… --out …` under mpirun -np NP must fail with a
# message matching EXPECT (ARGS a list).
function(bridgelb_mpi_refusal what np case args expect)
  add_test(NAME mpi.refuses_${what}
           COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe -np ${np} $<TARGET_FILE:bridgelb> run ${case}
                   ${args} --out ${MPI_WORK}/refuses_${what} --quiet)
  set_tests_properties(mpi.refuses_${what} PROPERTIES LABELS mpi TIMEOUT 120 PASS_REGULAR_EXPRESSION "${expect}"
    ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")
endfunction()
# A rank grid the DEM box cannot hold is refused.
set(dem_box ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint/dem_box.toml)
bridgelb_mpi_refusal(dem_thin_blocks 8 ${dem_box}
  "--set;dem.inject.enabled=false;--set;checkpoint.every_steps=0;--ranks-grid;1x1x8"
  "--ranks-grid 1x1x8: the DEM domain's 6 mm along z cut 8 times gives blocks 0.75 mm wide, less than the contact range")

# The unresolved coupled mode on several ranks (docs/validation.md, "MPI: the unresolved mode"):
# the fluid is cut into blocks as in the fluid mode, every rank holds every grain, and the
# coupling's field samples at the kernel cells are completed over the ranks exactly, so a run
# is the one-rank run bit for bit (tests/mpi/coupled_ranks.cmake: grains and populations
# digests, the loss series and grains CSV byte for byte). Four 0.5 mm grains settling through
# the cuts of a closed box (tests/mpi/unresolved_settling.toml, 288 steps, 0.7 s on one rank)
# on 2 and 4 ranks with the automatic grids (1x1x2, 1x2x2) and on 2x2x1, 2x1x1.
function(bridgelb_mpi_coupled_test name case configs files)
  cmake_parse_arguments(M "" "" "SETS" ${ARGN})
  string(REPLACE ";" "," sets "${M_SETS}")
  add_test(NAME mpi.${name}
           COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                   -DCASE=${case} -DNAME=${name} -DCONFIGS=${configs} -DFILES=${files} -DSETS=${sets}
                   -DWORKDIR=${MPI_WORK}/${name} -P ${MPI_DIR}/coupled_ranks.cmake)
  set_tests_properties(mpi.${name} PROPERTIES LABELS mpi TIMEOUT 300 PROCESSORS 2
    ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
endfunction()
bridgelb_mpi_coupled_test(unresolved_settling ${MPI_DIR}/unresolved_settling.toml 2,4,4:2x2x1,2:2x1x1
                          unresolved_settling_grains.csv)
# The same with periodic x and y, the grains' kernels wrapping round seams split between ranks.
bridgelb_mpi_coupled_test(unresolved_settling_periodic ${MPI_DIR}/unresolved_settling_periodic.toml
                          2:2x1x1,4:2x2x1 unresolved_settling_periodic_grains.csv)
# The mouth comparison's unresolved case (cases/mouth-comparison/unresolved.toml: the wellbore
# crop with its fracture, Bouzidi walls, pressure faces, power-law mud, the pill and injection,
# bridge detection; 0.1 s, 16 grains injected, a bridge at 59 ms), 2 and 4 ranks.
bridgelb_mpi_coupled_test(mouth_unresolved ${CMAKE_SOURCE_DIR}/cases/mouth-comparison/unresolved.toml 2,4
                          mouth_unresolved_loss.csv SETS output.vtk=false simulation.name=mouth_unresolved)
# A pour into a fracture (tests/mpi/unresolved_pour.toml: the wellbore crop, 1.5 mm aperture,
# 0.5-0.8 mm grains, 150 in the pill and 160 injected, a bridge at 48 ms; 640 steps, 3 s on one
# rank): injected counts, the loss series (Q, Q/Q0, regions, bridges) and the end state bitwise
# one rank's on 2 and 4 ranks and on 2x2x1.
bridgelb_mpi_coupled_test(unresolved_pour ${MPI_DIR}/unresolved_pour.toml 2,4,4:2x2x1 unresolved_pour_loss.csv)
# The same pour with the mud's temperature (hot fracture faces, the pipe wall warmer than the mud):
# the D3Q7 lattice decomposed as the fluid's, ∇·U of the porous advection across the cuts from
# the neighbours' planes of U, the grains heated from the temperature at their centres (the
# stencil's cells from the ranks holding them, summed in one rank's order); bitwise one rank's.
set(pour_thermal thermal.enabled=true thermal.conductivity=40 thermal.heat_capacity=1000
                 thermal.initial_temperature=300 thermal.wall_temperature=350
                 thermal.fracture_temperature=420)
bridgelb_mpi_coupled_test(unresolved_pour_thermal ${MPI_DIR}/unresolved_pour.toml 2,4:2x2x1
                          unresolved_pour_thermal_loss.csv SETS ${pour_thermal} simulation.name=unresolved_pour_thermal)

# Restart of the unresolved mode across rank counts: the pour (injection, the loss monitor and
# bridges, the power-law mud's local ν, ε, K, U and the force field of the porous fluid) stopped
# every 160 steps and restarted along 1 → 2 → 4 (2x2x1) → 1 ranks ends bit for bit the straight
# one-rank run: the populations and grains digests and the summary's study and grains entries;
# the 2-rank stage twice gives bitwise the same checkpoint. The settling box the same along
# 2 → 4 → 1 (the grains' kernels across the cuts, no injection). With the mud's temperature
# along 2 → 4 → 1 → 2 (the thermal digest compared too; the summary's study figures are not:
# a chain that starts on 2 ranks sums the first outflow, Q0, in another order, ~1 ulp).
bridgelb_mpi_restart_test(unresolved_pour ${MPI_DIR}/unresolved_pour.toml 160
  STAGES 1 2 4:2x2x1 1 AGAIN 1 DIGEST populations_digest grains_digest SUMMARY_KEYS study grains
  SETS simulation.end_time=0)
bridgelb_mpi_restart_test(unresolved_pour_thermal ${MPI_DIR}/unresolved_pour.toml 160
  RUN_NAME unresolved_pour STAGES 2 4:2x2x1 1 2 DIGEST populations_digest grains_digest
  SUMMARY_KEYS grains SETS simulation.end_time=0 ${pour_thermal})
bridgelb_mpi_restart_test(unresolved_settling ${MPI_DIR}/unresolved_settling.toml 96
  STAGES 2 4 1 DIGEST populations_digest grains_digest SUMMARY_KEYS grains
  SETS simulation.end_time=0)

# The resolved coupled mode on several ranks (docs/validation.md, "MPI: the resolved mode"):
# the fluid cut into blocks, every rank holding every grain; a marker or grain whose stencil or
# cells lie in one block is summed there, one that straddles a cut gets each cell's values from
# the rank holding it and every rank sums them with one lattice's arithmetic, so a run is the
# one-rank run bit for bit (tests/mpi/coupled_ranks.cmake: both digests, the counts, the loss
# series and grains CSV byte for byte). The quickstart to 20 ms (480 steps: the pill and 4 grains
# injected, Bouzidi walls, two pressure faces, power-law mud, lubrication; grains across the
# cuts) on 2 (1x1x2), 2x2x1 and 4 (1x2x2) ranks.
bridgelb_mpi_coupled_test(resolved_quickstart ${CMAKE_SOURCE_DIR}/cases/quickstart.toml 2,4:2x2x1,4
                          resolved_quickstart_loss.csv,resolved_quickstart_grains.csv
                          SETS simulation.end_time=0.02 output.vtk=false output.particles=false
                               simulation.name=resolved_quickstart)
# With the mud's temperature (hot fracture faces; the advective form's ∇·U across the cuts,
# the grains heated from six samples outside each): the thermal digest and the hottest grain too.
bridgelb_mpi_coupled_test(resolved_quickstart_thermal ${CMAKE_SOURCE_DIR}/cases/quickstart.toml 2,4:1x2x2
                          resolved_quickstart_thermal_loss.csv
                          SETS simulation.end_time=0.01 output.vtk=false output.particles=false
                               simulation.name=resolved_quickstart_thermal ${pour_thermal})
# Restart across rank counts: stopped every 160 steps along 2 → 4 (2x2x1) → 1 ranks, the
# quickstart with the mud's temperature ends bit for bit as the straight one-rank run (both
# digests, the thermal digest, the summary's grains entry); the 2-rank stage run twice writes
# bitwise the same checkpoint.
bridgelb_mpi_restart_test(resolved_quickstart_thermal ${CMAKE_SOURCE_DIR}/cases/quickstart.toml 160
  STAGES 2 4:2x2x1 1 AGAIN 0 DIGEST populations_digest grains_digest SUMMARY_KEYS grains
  SETS simulation.end_time=0 output.vtk=false output.particles=false simulation.name=resolved_quickstart_thermal ${pour_thermal})

# A checkpoint is the file one rank writes, whatever the rank grid: each rank writes its
# block's part of the lattice's datasets in turn (solid cells as 0), so the pipe's /fluid part
# written on 4 ranks (2x2x1) is bitwise the one-rank file's.
add_test(NAME mpi.checkpoint_any_ranks
         COMMAND sh -c "rm -rf ${MPI_WORK}/checkpoint_any_ranks && $<TARGET_FILE:bridgelb> run ${MPI_DIR}/pipe.toml --threads 1 --set simulation.steps=100 --set checkpoint.every_steps=100 --out ${MPI_WORK}/checkpoint_any_ranks/one --quiet > /dev/null && ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe -np 4 $<TARGET_FILE:bridgelb> run ${MPI_DIR}/pipe.toml --threads 1 --ranks-grid 2x2x1 --set simulation.steps=100 --set checkpoint.every_steps=100 --out ${MPI_WORK}/checkpoint_any_ranks/four --quiet > /dev/null && $<TARGET_FILE:bridgelb> checkpoint compare ${MPI_WORK}/checkpoint_any_ranks/one/checkpoints/pipe_step0000000100.h5 ${MPI_WORK}/checkpoint_any_ranks/four/checkpoints/pipe_step0000000100.h5 --part fluid")
set_tests_properties(mpi.checkpoint_any_ranks PROPERTIES LABELS mpi TIMEOUT 120 PROCESSORS 2
  ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")

# The fluid frames on ranks: one piece per rank joined by a .pvti that the series lists.
add_test(NAME mpi.unresolved_frames
         COMMAND sh -c "rm -rf ${MPI_WORK}/unresolved_frames && ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe -np 2 $<TARGET_FILE:bridgelb> run ${MPI_DIR}/unresolved_settling.toml --set output.vtk=true --set output.interval=0.06 --out ${MPI_WORK}/unresolved_frames --quiet > /dev/null && cd ${MPI_WORK}/unresolved_frames && ls unresolved_settling_fluid_00000288_p0.vti unresolved_settling_fluid_00000288_p1.vti && grep -c '<Piece ' unresolved_settling_fluid_00000288.pvti && grep -c 'fluid_[0-9]*.pvti' unresolved_settling.pvd")
set_tests_properties(mpi.unresolved_frames PROPERTIES LABELS mpi TIMEOUT 120 PASS_REGULAR_EXPRESSION "_p1.vti\n2\n3\n"
  ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")

# Divided grains' frames: each rank writes its own grains and contacts as a piece, joined by a
# .pvtp that the series lists (the clusters and bridges from rank 0's snapshot of all grains).
# The pour to 50 ms on 2 ranks against one, read as ParaView reads them (vtkXMLPPolyDataReader,
# tools/compare_dem_frames.py): the same grains and labels, positions within 1e-9 m to 25 ms
# (as mpi.divided_unresolved_pour), and the bridge of 48 ms in the last frame.
add_test(NAME mpi.divided_unresolved_frames
         COMMAND sh -c "rm -rf ${MPI_WORK}/divided_frames && $<TARGET_FILE:bridgelb> run ${MPI_DIR}/unresolved_pour.toml --set simulation.end_time=0.05 --set output.vtk=true --set output.particles=true --set output.interval=0.0125 --out ${MPI_WORK}/divided_frames/one --quiet > /dev/null && ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe -np 2 $<TARGET_FILE:bridgelb> run ${MPI_DIR}/unresolved_pour.toml --grains divided --set simulation.end_time=0.05 --set output.vtk=true --set output.particles=true --set output.interval=0.0125 --out ${MPI_WORK}/divided_frames/two --quiet > /dev/null && grep -c '_p1.vtp' ${MPI_WORK}/divided_frames/two/unresolved_pour_grains_00000320.pvtp && /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/compare_dem_frames.py ${MPI_WORK}/divided_frames/one/unresolved_pour.pvd ${MPI_WORK}/divided_frames/two/unresolved_pour.pvd --max-dx 1e-9 --until 0.025 && echo frames-agree")
set_tests_properties(mpi.divided_unresolved_frames PROPERTIES LABELS mpi TIMEOUT 300 PROCESSORS 2
  PASS_REGULAR_EXPRESSION "(^|\n)1\n.*t = 0.05 s  grains [0-9]+  max[^\n]*in bridges [1-9][0-9]*/[1-9].*frames-agree"
  ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")

# GoogleTest cases that run on several ranks (tests/mpi/unit/: the divided grains' per-grain
# exchanges), on 2 and 4 ranks; each rank checks its share and any failing rank fails the run.
file(GLOB BRIDGELB_MPI_UNIT_TESTS CONFIGURE_DEPENDS ${MPI_DIR}/unit/*.cpp)
add_executable(bridgelb_mpi_unit_tests ${BRIDGELB_MPI_UNIT_TESTS})
target_link_libraries(bridgelb_mpi_unit_tests PRIVATE GTest::gtest)
bridgelb_link_whole(bridgelb_mpi_unit_tests)
foreach(np 2 4)
  add_test(NAME mpi.unit_np${np}
           COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe -np ${np} $<TARGET_FILE:bridgelb_mpi_unit_tests>)
  set_tests_properties(mpi.unit_np${np} PROPERTIES LABELS mpi TIMEOUT 120 PROCESSORS 2
    ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
endforeach()

# The unresolved mode with its grains divided between the ranks (`--grains divided`; docs/
# validation.md, "MPI: divided grains"): each rank steps the grains of its block, holds copies
# of the others' within the contact range and the kernel's reach, and completes each grain's
# kernel sums with the ranks holding it. Against the one-rank run (tests/mpi/divided_ranks.cmake):
# the settling box (4 grains crossing the cuts, 288 steps) to the CSV's 9 digits over the whole
# run; the pour into a fracture (a pill of 150 grains and 160 injected by 0.1 s, Bouzidi walls,
# grains lost through the fracture outlet, the loss monitor and the bridge detected across
# ranks) within 1e-9 m up to 25 ms (measured 1e-10 m at 20–25 ms on 2 and 4 ranks, the CSV's
# last digit), after which the dense pill's contacts amplify the DEM's other order of the force
# sums (4.5e-7 m at 30 ms, 1.5e-5 m at 55 ms) and the injector's overlap tests may then place
# other grains (on 2x2x1: 203 grains at 55 ms against 213); the bridge forms in every run.
function(bridgelb_mpi_divided_test name case configs max_dx until)
  cmake_parse_arguments(M "" "MAX_DT" "SETS;SUMMARY_KEYS" ${ARGN})
  string(REPLACE ";" "," sets "${M_SETS}")
  string(REPLACE ";" "," keys "${M_SUMMARY_KEYS}")
  add_test(NAME mpi.divided_${name}
           COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DCASE=${case}
                   -DNAME=${name} -DCONFIGS=${configs} -DMAX_DX=${max_dx} -DUNTIL=${until}
                   -DTOOLS=${CMAKE_SOURCE_DIR}/tools -DSETS=${sets} -DSUMMARY_KEYS=${keys} -DMAX_DT=${M_MAX_DT}
                   -DWORKDIR=${MPI_WORK}/divided_${name}
                   -P ${MPI_DIR}/divided_ranks.cmake)
  set_tests_properties(mpi.divided_${name} PROPERTIES LABELS mpi TIMEOUT 300 PROCESSORS 2
    ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
endfunction()
bridgelb_mpi_divided_test(unresolved_settling ${MPI_DIR}/unresolved_settling.toml 2,4,4:2x2x1 1e-12 1)
# Periodic lattices: the blocks join across the seams (DemBlocks::lattice), so a grain's copies
# reach the blocks its kernel wraps round to, and a grain that crosses a seam migrates to the
# block beyond it. The periodic settling box (three grains thrown across both seams, from the
# corner block of 2x2x1 into the opposite one) against one rank: the grains CSV to its 9 digits
# (measured: equal); with the blocks not joined, 3.9 mm off (the test fails).
bridgelb_mpi_divided_test(unresolved_settling_periodic ${MPI_DIR}/unresolved_settling_periodic.toml
  2:2x1x1,2:1x2x1,4:2x2x1 1e-12 1)
bridgelb_mpi_divided_test(unresolved_pour ${MPI_DIR}/unresolved_pour.toml 2,4:2x2x1 1e-9 0.025
  SETS output.grains_csv=true output.grains_csv_interval=0.005 SUMMARY_KEYS bridge)
# With the mud's temperature (the hot fracture faces above): each rank samples its cells for its
# grains and copies, the owners complete the samples (exact: each cell is one rank's) and heat
# their grains, the copies take the owner's temperature. The grains' temperatures in the CSV
# (T_K) within 1e-5 K of one rank's up to 25 ms (measured: equal to 10 ms, the 12th digit at
# 15 ms, 2.2e-6 / 3.2e-6 K at 20–25 ms on 2 / 2x2x1 ranks: the 1e-10 m of the positions in
# the faces' gradient of ~1e5 K/m; 0.15 K at 30 ms as the positions drift).
bridgelb_mpi_divided_test(unresolved_pour_thermal ${MPI_DIR}/unresolved_pour.toml 2,4:2x2x1 1e-9 0.025
  MAX_DT 1e-5
  SETS output.grains_csv=true output.grains_csv_interval=0.005 ${pour_thermal}
       simulation.name=unresolved_pour_thermal SUMMARY_KEYS bridge)
# What divided grains do not support yet is refused, naming the option.
bridgelb_mpi_refusal(divided_one_rank 1 ${MPI_DIR}/unresolved_settling.toml "--grains;divided"
  "--grains divided divides the grains between MPI ranks")
# The resolved mode with divided grains: each rank holds the grains whose markers' stencils,
# enclosed cells or lubrication gaps reach its block or its own grains (r_max + 3 dx; 2 r_max +
# the lubrication range), the forcing's and the enclosed momentum's sums completed among the
# ranks holding each grain (exact: each term is one rank's), the copies refreshed after each
# step (the forcing reads their velocities), the enclosed momenta, the loads and the virtual
# mass's memory following each grain by its id through the list builds' migrations. Against
# one rank, the quickstart to 20 ms (the pill, 4 grains injected, lubrication, grains across the
# cuts): within 1e-8 m (measured: equal to the CSV's digits to 2.5 ms, then the DEM's and the
# lubrication's force sums in another order: 1.1e-9 m at 7.5 ms on 1x1x2).
bridgelb_mpi_divided_test(resolved_quickstart ${CMAKE_SOURCE_DIR}/cases/quickstart.toml 2,4:2x2x1 1e-8 0.02
  SETS simulation.end_time=0.02 output.vtk=false output.particles=false output.grains_csv=true
       output.grains_csv_interval=0.0025 simulation.name=resolved_quickstart)
# With the mud's temperature: each grain feels the mud at six points 1.5 dx outside it, whose
# cells lie within the copies' reach (r + 3 dx); every rank holding the grain samples its cells
# and the owner completes them (exact), heats its grain and gives the copies its temperature.
# Against one rank to 20 ms: positions within 1e-8 m, temperatures within 3e-5 K (measured:
# equal to 2.5 ms, then at most 6.8e-6 K on 2 ranks, 6.5e-8 K on 2x2x1: what the positions'
# 1e-9 m give in the mud's gradient of ~1e5 K/m at the mouth; with the owners' completion of
# the samples switched off, 0.034 K at 2.5 ms and 0.96 K at 12.5 ms).
bridgelb_mpi_divided_test(resolved_quickstart_thermal ${CMAKE_SOURCE_DIR}/cases/quickstart.toml 2,4:2x2x1 1e-8 0.02
  MAX_DT 3e-5
  SETS simulation.end_time=0.02 output.vtk=false output.particles=false output.grains_csv=true
       output.grains_csv_interval=0.0025 simulation.name=resolved_quickstart_thermal ${pour_thermal})
# Restart with divided grains (tests/mpi/divided_restart.cmake): a checkpoint holds the owners'
# grains gathered in id order with their springs and the coupler's memory of each (the file one
# rank writes), and a restart on any rank count divides them anew. The settling box along
# 2 → 4 (2x2x1) → 1 ranks, 96 steps a stage, against one straight rank to the CSV's 9 digits
# (measured: equal); the pour (injection, outlets, the loss monitor, the bridge at 48 ms) along
# 2 → 4 (2x2x1) → 1 → 2, 80 steps (12.5 ms) a stage, within 1e-9 m of one rank up to 25 ms as
# mpi.divided_unresolved_pour, the bridge formed; its 2-rank stage twice bitwise the same
# checkpoint.
function(bridgelb_mpi_divided_restart_test name case stages every max_dx until)
  cmake_parse_arguments(M "" "AGAIN;MAX_DT" "SETS;SUMMARY_KEYS" ${ARGN})
  string(REPLACE ";" "," sets "${M_SETS}")
  string(REPLACE ";" "," keys "${M_SUMMARY_KEYS}")
  set(again)
  if(DEFINED M_AGAIN)
    set(again -DAGAIN=${M_AGAIN})
  endif()
  add_test(NAME mpi.divided_restart_${name}
           COMMAND ${CMAKE_COMMAND} -DBRIDGELB=$<TARGET_FILE:bridgelb> -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DCASE=${case}
                   -DNAME=${name} -DSTAGES=${stages} -DEVERY=${every} -DMAX_DX=${max_dx} -DUNTIL=${until}
                   -DTOOLS=${CMAKE_SOURCE_DIR}/tools -DSETS=${sets} -DSUMMARY_KEYS=${keys} -DMAX_DT=${M_MAX_DT} ${again}
                   -DWORKDIR=${MPI_WORK}/divided_restart_${name}
                   -P ${MPI_DIR}/divided_restart.cmake)
  set_tests_properties(mpi.divided_restart_${name} PROPERTIES LABELS mpi TIMEOUT 300 PROCESSORS 2
    ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
endfunction()
bridgelb_mpi_divided_restart_test(unresolved_settling ${MPI_DIR}/unresolved_settling.toml
  2,4:2x2x1,1 96 1e-12 1)
bridgelb_mpi_divided_restart_test(unresolved_pour ${MPI_DIR}/unresolved_pour.toml
  2,4:2x2x1,1,2 80 1e-9 0.025 AGAIN 0
  SETS output.grains_csv_interval=0.005 SUMMARY_KEYS bridge)
# With the mud's temperature: the grains' temperatures and the thermal lattice cross the
# restarts too (temperatures within 1e-5 K to 25 ms, as mpi.divided_unresolved_pour_thermal).
bridgelb_mpi_divided_restart_test(unresolved_pour_thermal ${MPI_DIR}/unresolved_pour.toml
  2,4:2x2x1,1 80 1e-9 0.025 MAX_DT 1e-5
  SETS output.grains_csv_interval=0.005 ${pour_thermal} simulation.name=unresolved_pour_thermal
  SUMMARY_KEYS bridge)
# The resolved mode: the enclosed-fluid momenta of the last step and the virtual mass's memory
# (the loop's) of the owners' grains, gathered in id order with the grains; a restart divides
# them anew and each follows its grain by its id. The quickstart (the pill, injection,
# lubrication) along 2 → 4 (2x2x1) → 1 ranks, 160 steps a stage (to 20 ms), within 1e-8 m of
# one straight rank (as mpi.divided_resolved_quickstart), its 2-rank stage twice bitwise.
bridgelb_mpi_divided_restart_test(resolved_quickstart ${CMAKE_SOURCE_DIR}/cases/quickstart.toml
  2,4:2x2x1,1 160 1e-8 0.02 AGAIN 0
  SETS output.vtk=false output.particles=false output.grains_csv_interval=0.0025
       simulation.name=resolved_quickstart)
# ... and with the mud's temperature (temperatures within 3e-5 K, as
# mpi.divided_resolved_quickstart_thermal; measured 9.2e-6 K at 17.5 ms, 1.4e-9 m).
bridgelb_mpi_divided_restart_test(resolved_quickstart_thermal ${CMAKE_SOURCE_DIR}/cases/quickstart.toml
  2,4:2x2x1,1 160 1e-8 0.02 MAX_DT 3e-5
  SETS output.vtk=false output.particles=false output.grains_csv_interval=0.0025
       simulation.name=resolved_quickstart_thermal ${pour_thermal})
