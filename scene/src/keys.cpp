#include "scour/scene/keys.hpp"

#include "scour/scene/case.hpp"
#include "scour/scene/dry_case.hpp"
#include "scour/coupling/keys.hpp"
#include "scour/fluid/keys.hpp"
#include "scour/sediment/keys.hpp"

#include <array>

namespace scour::scene {

namespace {
using K = KeyType;

// A key that a module's params struct owns: name, unit and range from its declaration.
constexpr KeySpec owned(const core::Param& p, KeyType type, std::string_view default_value,
                        std::string_view description) {
  return KeySpec{p.key, type, p.unit, default_value, p.range, "", description};
}

// clang-format off
constexpr std::array kKeys{
  KeySpec{"case.name", K::String, "-", "auto", {}, "", "Name of the case; default the file stem."},
  KeySpec{"case.dimension", K::Integer, "-", "2", core::closed(2, 3), "", "Spatial dimension: 2 (x along the flume, y up) or 3 (z up)."},
  KeySpec{"case.seed", K::Integer, "-", "0", core::closed(0, 2147483647), "", "Seed of the initial perturbation particles.jitter (scour ensemble gives member k the seed k); no effect with jitter 0."},

  KeySpec{"time.end", K::Number, "s", "", core::open_closed(0, 1e6), "", "Simulated duration."},
  owned(fluid::key::time_courant, K::Number, "0.2", "Courant number C: dt <= C spacing / u_max."),
  owned(fluid::key::time_dt_max, K::Number, "1e-3", "Largest time step."),
  owned(fluid::key::time_viscous_number, K::Number, "0.2", "dt <= C_nu spacing^2 / viscosity."),

  owned(fluid::key::particles_spacing, K::Number, "", "Particle spacing l0 (the particle diameter)."),
  KeySpec{"particles.jitter", K::Number, "spacing", "0.0", core::closed(0, 0.1), "", "Every water and sediment particle starts moved by a uniform random fraction in [-jitter, jitter] of the spacing along each axis, drawn from case.seed (walls and bed stay on their lattice); 0: the lattice. scour ensemble uses 0.01 when this is 0."},

  KeySpec{"domain.min", K::Vector, "m", "auto", {}, "", "Lower corner of the domain; moving particles beyond it are removed and counted (series column n_removed). Default: geometry bounds minus half their extent."},
  KeySpec{"domain.max", K::Vector, "m", "auto", {}, "", "Upper corner of the domain. Default: geometry bounds plus half their extent."},

  owned(fluid::key::fluid_density, K::Number, "1000.0", "Water density rho."),
  owned(fluid::key::fluid_viscosity, K::Number, "1e-6", "Kinematic (eddy) viscosity nu of eq. (1)."),
  KeySpec{"fluid.gravity", K::Vector, "m/s2", "auto", {}, "", "Gravity vector; default [0, -9.81] in 2D, [0, 0, -9.81] in 3D."},
  KeySpec{"fluid.scheme", K::String, "-", "\"paper\"", {}, core::choices<fluid::kSchemePresetNames>, "Preset of the fluid options below; single keys override it. paper = what the reference paper did (p-hat gradient, standard Laplacian, PND source with gamma 0.2, collision); accurate = paper + gradient correction with its work limiter + Fickian shifting + gamma 0.1 (chosen from the scheme benchmark, docs/performance.md)."},
  KeySpec{"fluid.gradient", K::String, "-", "preset", {}, core::choices<fluid::kGradientNames>, "Pressure gradient, eq. (2): paper = (p_j - p_i), min = (p_j - min p), cmps = ((p_i + p_j) - (min p_i + min p_j)) (Khayyer & Gotoh 2008, momentum-conserving)."},
  KeySpec{"fluid.gradient_correction", K::Boolean, "-", "preset", {}, "", "Gradient correction GC (Khayyer & Gotoh 2011): a corrective matrix makes the gradient exact for linear fields on disordered particles; falls back to the plain form where the matrix is ill-conditioned (free surface)."},
  KeySpec{"fluid.gradient_correction_limiter", K::Boolean, "-", "preset", {}, "", "With gradient_correction: removes, per particle, the part of the correction (corrected minus plain gradient) that would do positive work on it, along its velocity at the start of the step, so that the correction never feeds the water energy; preset accurate: true, paper: false."},
  KeySpec{"fluid.laplacian", K::String, "-", "preset", {}, core::choices<fluid::kLaplacianNames>, "Laplacian of the PPE matrix and the viscous term: standard = eq. (3); hl = higher-order kernel r_e/r^3 (Khayyer & Gotoh 2010), normalised on the lattice."},
  KeySpec{"fluid.source", K::String, "-", "preset", {}, core::choices<fluid::kSourceNames>, "Source of the pressure Poisson equation: pnd = gamma (rho/dt^2)(n*-n0)/n0 (the paper); mixed = -(rho/dt) div u* + gamma (rho/dt^2)(n*-n0)/n0 (Tanaka & Masunaga 2010); hs-ecs = (rho/(n0 dt)) Dn*/Dt with the error-compensating terms (Khayyer & Gotoh 2009, 2011)."},
  KeySpec{"fluid.surface_detection", K::String, "-", "preset", {}, core::choices<fluid::kSurfaceDetectionNames>, "Free surface: pnd = n* < beta n0 (the paper); count = N < beta_N N0; pnd+count = both tests must hold."},
  KeySpec{"fluid.surface_pressure", K::String, "-", "preset", {}, core::choices<fluid::kSurfacePressureNames>, "Pressure held at free-surface particles: zero (p = 0 at the particle centre, the paper); hydrostatic (the weight of the half spacing of water between the centre and the surface, rho max(0, -g.n) l0/2, n the outward normal: right at rest, too high where the water accelerates); extrapolated (max(0, b l0/2), b the slope of the last step's pressure across the surface among the neighbours: rho g l0/2 at rest, 0 in free fall; it needs the quiet field of gradient correction, without which the tank's pressure drifts up)."},
  owned(fluid::key::fluid_surface_beta, K::Number, "0.97", "beta of the PND free-surface test."),
  owned(fluid::key::fluid_surface_count_beta, K::Number, "0.85", "beta_N of the neighbour-count free-surface test."),
  owned(fluid::key::fluid_re_pnd, K::Number, "2.1", "Influence radius of the PND, gradient and source, in spacings."),
  owned(fluid::key::fluid_re_laplacian, K::Number, "3.1", "Influence radius of the Laplacian and PPE matrix, in spacings (>= re_pnd)."),
  KeySpec{"fluid.collision", K::Boolean, "-", "preset", {}, "", "Pairwise collision model for particles closer than collision_distance."},
  owned(fluid::key::fluid_collision_distance, K::Number, "0.85", "Collision distance, in spacings."),
  owned(fluid::key::fluid_collision_restitution, K::Number, "0.2", "Restitution of the collision model."),
  owned(fluid::key::fluid_source_relaxation, K::Number, "preset", "Relaxation gamma of the PND source term (1 = bare equation); preset paper: 0.2."),
  owned(fluid::key::fluid_compressibility, K::Number, "preset", "Artificial compressibility alpha: adds rho alpha p / dt^2 to the PPE diagonal; preset paper: 0.45e-9."),
  KeySpec{"fluid.clamp_negative_pressure", K::Boolean, "-", "preset", {}, "", "Set negative solved pressures to 0."},
  KeySpec{"fluid.dynamic_stabilisation", K::Boolean, "-", "preset", {}, "", "Dynamic stabilisation (after Tsuruta, Khayyer & Gotoh 2013): momentum-conserving velocity corrections that push pairs closer than ds_distance apart; an alternative to the collision model."},
  owned(fluid::key::fluid_ds_distance, K::Number, "0.9", "Pair distance below which dynamic stabilisation acts, in spacings."),
  owned(fluid::key::fluid_ds_relaxation, K::Number, "0.5", "Fraction of the distance deficit that dynamic stabilisation restores per step."),
  KeySpec{"fluid.shifting", K::String, "-", "preset", {}, core::choices<fluid::kShiftingNames>, "Particle shifting after the pressure correction: none (the paper) or fickian (positions diffuse down the particle-concentration gradient, tangentially at the free surface; velocities unchanged)."},
  owned(fluid::key::fluid_shifting_coefficient, K::Number, "preset", "alpha of the Fickian shift dr = -alpha l0^2 grad C, per step."),
  owned(fluid::key::fluid_shifting_max, K::Number, "preset", "Cap on one particle's shift per step, in spacings."),
  KeySpec{"fluid.turbulence", K::String, "-", "\"none\"", {}, core::choices<fluid::kTurbulenceNames>, "Turbulence closure of the viscous term: none = molecular viscosity only (the paper); sps = the sub-particle-scale model (Gotoh, Shibahara & Sakai 2001), a Smagorinsky eddy viscosity nu_t = (C_s Delta)^2 |S| from the particle strain rate, added to fluid.viscosity."},
  owned(fluid::key::fluid_smagorinsky, K::Number, "0.12", "Smagorinsky constant C_s of the SPS eddy viscosity."),
  owned(fluid::key::fluid_sps_length, K::Number, "1.0", "Mixing length Delta of the SPS eddy viscosity, in spacings."),
  KeySpec{"fluid.sps_form", K::String, "-", "\"laplacian\"", {}, core::choices<fluid::kSpsFormNames>, "How the SPS stress enters: laplacian = div((nu + nu_t) grad u) in a momentum-conserving pair form; stress = that plus div(nu_t (grad u)^T), the whole deviatoric stress 2 nu_t S."},
  KeySpec{"fluid.skip_inactive", K::Boolean, "-", "false", {}, "", "Leave wall, dummy and bed particles with no water or grain within two neighbour-grid cells out of the step's grid and operators (they cannot touch the flow); false keeps every particle in."},
  KeySpec{"fluid.store_order", K::String, "-", "\"slices\"", {}, core::choices<fluid::kStoreOrderNames>, "Order the particle store is sorted into every 25 steps: slices, by slices a quarter spacing thick across the longest side of the water's bounding box (the pressure matrix's rows then follow a line sweeping the flow, in which cg-ssor needs fewer iterations); cells, by neighbour-grid cells. Only the round-off differs."},
  KeySpec{"fluid.dry_walls", K::String, "-", "\"dummy\"", {}, core::choices<fluid::kDryWallsNames>, "Fixed wall particles with no water, sediment or grain within the Laplacian's radius (a wall under a sand bed, inside a thick wall): dummy = they carry no pressure, like the paper's inner wall particles (E = 1), and the pressure equation has no row for them; unknown = a pressure unknown like every other wall particle, as in earlier versions (a buried chain of them slows the solver). A wall gets its row back as soon as water comes within reach."},
  owned(fluid::key::fluid_neighbour_skin, K::Number, "0.5", "Extra neighbour-list radius: the list is kept, across steps, until some particle has moved by half of it."),

  KeySpec{"solver.type", K::String, "-", "\"auto\"", {}, core::choices<fluid::kSolverTypeNames>, "Pressure solver: conjugate gradient (warm-started) with incomplete Cholesky, Jacobi, block-SSOR (Eisenstat form; in 2D with a modified diagonal that keeps the row sums) or aggregation-multigrid (one cycle, see solver.amg_cycle) preconditioner, or CHOLMOD direct; cg-hypre: hypre's CG with one BoomerAMG V-cycle (one thread; only where the build found libhypre-dev); auto: cg-ssor below 4000 unknowns; from there it probes the first such system and every 200th after it (cg-ssor and cg-amg both solve it) and keeps the cheaper by their iterations, one cg-amg iteration counted as 3.9 cg-ssor ones, until the next probe (summary.json: ppe_solves, ppe_probes)."},
  owned(fluid::key::solver_tolerance, K::Number, "1e-8", "Relative residual of the iterative solvers."),
  owned(fluid::key::solver_max_iterations, K::Integer, "2000", "Iteration limit of the iterative solvers."),
  owned(fluid::key::solver_amg_overcorrection, K::Number, "1.8", "cg-amg (and auto's large systems): factor on each multigrid level's coarse-grid correction (over-correction of plain aggregation); 1 = the plain V-cycle of earlier versions."),
  owned(fluid::key::solver_amg_reuse, K::Integer, "8", "cg-amg (and auto's large systems): solves one multigrid hierarchy serves before it is rebuilt; between rebuilds the finest level takes each new matrix and its rows keep their aggregates through the particle ids, the coarse levels stay as built (8: 8 % off the seawall case at 10 mm, docs/performance.md). 1 rebuilds it for every solve (earlier versions, bit for bit). A checkpoint carries the hierarchy, so a resumed run goes on bit for bit."),
  KeySpec{"solver.amg_cycle", K::String, "-", "\"w\"", {}, core::choices<fluid::kAmgCycleNames>, "cg-amg's multigrid cycle: w = the first coarse level solved by two cycles (fewer iterations for the same work); v = one cycle per level. The solver of earlier versions is v with solver.amg_overcorrection = 1."},

  owned(fluid::key::stability_max_speed, K::Number, "50.0", "A particle faster than this stops the run (exit 3)."),
  owned(fluid::key::stability_max_pnd_ratio, K::Number, "5.0", "k: a moving particle whose particle number density exceeds k n0 stops the run (exit 3); measured: water below 1.3 n0, water trapped under dem-mode grains up to 3.03 n0 (docs/user-guide.md)."),
  owned(fluid::key::stability_outside_margin, K::Number, "20.0", "A moving particle farther than this beyond the domain box after a step stops the run (exit 3); nearer ones are removed and counted (n_removed)."),
  owned(fluid::key::stability_max_failed_solves, K::Integer, "5", "Consecutive non-converged pressure solves that stop the run (exit 3)."),

  KeySpec{"walls.layers", K::Integer, "-", "3", core::closed(2, 8), "", "Default wall thickness in particles: one surface layer (kind 0) plus dummies (kind 1)."},

  KeySpec{"water[].min", K::Vector, "m", "", {}, "", "Lower corner of a box filled with water particles (cell-centred lattice)."},
  KeySpec{"water[].max", K::Vector, "m", "", {}, "", "Upper corner of the water box."},
  KeySpec{"water[].velocity", K::Vector, "m/s", "auto", {}, "", "Initial velocity of the box's particles; default zero."},

  KeySpec{"tank[].min", K::Vector, "m", "", {}, "", "Inner lower corner of an open-top tank (floor and side walls)."},
  KeySpec{"tank[].max", K::Vector, "m", "", {}, "", "Inner upper corner (top of the side walls)."},
  KeySpec{"tank[].layers", K::Integer, "-", "auto", core::closed(2, 8), "", "Wall thickness in particles; default walls.layers."},

  KeySpec{"wall[].points", K::VectorList, "m", "", {}, "", "2D polyline of a wall's face (at least 2 points)."},
  KeySpec{"wall[].fluid_side", K::String, "-", "\"left\"", {}, core::choices<kFluidSideNames>, "Side of the direction of travel where the fluid is; layers go to the other side."},
  KeySpec{"wall[].layers", K::Integer, "-", "auto", core::closed(2, 8), "", "Wall thickness in particles; default walls.layers."},

  KeySpec{"bed[].surface", K::VectorList, "m", "auto", {}, "", "2D polyline of the movable bed's surface, x strictly increasing; the sand lies below it, down to bed[].base or bed[].thickness below the surface. Give either surface or min/max."},
  KeySpec{"bed[].thickness", K::Number, "m", "auto", core::above(0), "", "With surface: vertical thickness of the bed below its surface (bottom parallel to the surface)."},
  KeySpec{"bed[].base", K::Number, "m", "auto", {}, "", "With surface: level of a flat bed bottom (instead of thickness)."},
  KeySpec{"bed[].min", K::Vector, "m", "auto", {}, "", "Lower corner of a box-shaped (level) bed; its top face max.y is the bed surface."},
  KeySpec{"bed[].max", K::Vector, "m", "auto", {}, "", "Upper corner of a box-shaped bed."},

  KeySpec{"inflow[].base", K::Vector, "m", "", {}, "", "2D: bottom point [x, y] of a vertical inlet line; water particles are generated there, from y up to y + depth, moving towards +x."},
  KeySpec{"inflow[].depth", K::Number, "m", "", core::above(0), "", "Water depth at the inlet, rounded to whole particle rows (at least one)."},
  KeySpec{"inflow[].velocity", K::Number, "m/s", "auto", core::above(0), "", "Inflow velocity (towards +x). Give either velocity or discharge."},
  KeySpec{"inflow[].discharge", K::Number, "m2/s", "auto", core::above(0), "", "Unit discharge q; the velocity is q / (rows spacing), so the generated particles carry exactly q."},
  owned(coupling::key::inflow_buffer, K::Number, "4.0", "Length of the zone downstream of the inlet where the water moves with the prescribed velocity (a piston zone); sediment that reaches it is removed and counted (n_removed, n_removed_sediment)."),
  KeySpec{"inflow[].start", K::Number, "s", "0.0", core::at_least(0), "", "Time at which generation starts."},
  KeySpec{"inflow[].end", K::Number, "s", "auto", core::above(0), "", "Time at which generation stops; default never."},
  KeySpec{"outflow[].x", K::Number, "m", "", {}, "", "2D: seaward boundary; moving particles beyond it (x > outflow.x) and above the prescribed level are removed (series columns n_outflow, n_removed)."},
  KeySpec{"outflow[].level", K::VectorList, "m", "", {}, "", "Tailwater history: rows [time (s), level (m)], times strictly increasing, interpolated linearly and held beyond the ends (series column tailwater_set)."},

  KeySpec{"bed_profile.reference", K::VectorList, "m", "auto", {}, "", "Reference bed surface polyline for the scour_depth probes (x increasing); default the initial profile of the surface each probe measures."},
  owned(coupling::key::bed_profile_rest_speed, K::Number, "0.1", "Sediment slower than this that touches the bed (within 1.5 spacings of it, or of sediment that does) is sand: part of the sand surface z_sand that scour_depth and bed_volume measure. Faster sediment is in motion, not sand."),
  owned(coupling::key::bed_profile_gauge_radius, K::Number, "1.0", "Radius R of the round foot of the gauge that reads the sand surface: z_sand is where a ball of radius R lowered at a column's x touches the sand discs (diameter spacing); 0 = the upper envelope of the discs. A pit narrower than the foot reads shallower than its bottom."),

  KeySpec{"sediment.mode", K::String, "-", "\"pickup\"", {}, core::choices<coupling::kSedimentModeNames>, "What a picked bed particle (and a sediment_box grain) becomes: pickup = a heavy MPS particle (kind 3) that never rejoins the bed (the paper); dem = a DEM grain (kind 3) moved by contacts, pressure gradient, drag and added mass, which rejoins the bed when it comes to rest on it (2D; docs/coupling.md)."},
  KeySpec{"sediment.resettle", K::Boolean, "-", "true", {}, "", "dem mode: a grain at rest on the bed rejoins it as a surface bed particle; false keeps every grain a DEM grain."},
  owned(coupling::key::sediment_resettle_speed, K::Number, "0.02", "dem mode: a grain whose mean speed over resettle_time is below this (it stays within resettle_speed x resettle_time of where it was) counts as at rest."),
  owned(coupling::key::sediment_resettle_time, K::Number, "0.05", "dem mode: time a grain must stay at rest, touching the bed, with supports whose contact forces can carry it (Coulomb statics, contact.friction), before it rejoins the bed."),
  owned(coupling::key::sediment_cover_ratio, K::Number, "0.9", "dem mode: a bed surface particle next to a resettled grain becomes an inner particle (kind 1) when the PND of the fixed particles around it reaches cover_ratio n0 (initial lattice: inner rows 0.99 n0, top row 0.68 n0) and no water particle is within 1.5 spacings of it."),
  owned(coupling::key::sediment_added_mass, K::Number, "0.5", "dem mode: added-mass coefficient C_m (sphere: 0.5); 0 switches the added mass off."),
  owned(coupling::key::sediment_fluid_radius, K::Number, "3.1", "dem mode: kernel radius of the fluid velocity and acceleration at a grain and of the spreading of its reaction over the water."),
  KeySpec{"sediment.pressure_reaction", K::String, "-", "\"balanced\"", {}, core::choices<coupling::kPressureReactionNames>, "dem mode: who gives the water the reaction of a grain's pressure-gradient force (its buoyancy): exchange = the grain-water exchange returns it with the drag, while the grain's cell in the pressure equation gives it too (buoyancy counted twice on the water side); field = the grain's cell in the pressure equation alone (a cell of water's buoyancy, 6/pi times the sphere's), the exchange returns drag, lift and added mass; balanced = the cell's, and the exchange returns drag, lift and added mass less the cell's excess (6/pi - 1) F_p, so that the water receives the grain's weight at terminal velocity (docs/coupling.md section 3); balanced-still = as balanced, but the excess taken back is that of the grain's still-water buoyancy, a constant (terminal velocity 4.0 % above the drag law's against balanced's 2.6 %). Both balanced forms take the excess back in full where water fills at least a quarter of the grain's kernel and in proportion to the water below that (a grain in a deposit, a film or a splash)."},
  KeySpec{"sediment.take_back_supported", K::Boolean, "-", "false", {}, "", "dem mode, balanced forms of pressure_reaction: take the cell's excess back also for the part of a grain's submerged weight that its contacts carry, as earlier versions did; false takes back only the part the water carries, in proportion (a grain at rest on the bed: none, so the water's pressure under it stays hydrostatic; a grain in open water: all)."},
  owned(coupling::key::sediment_lift, K::Number, "0", "dem mode: lift coefficient C_L of F_L = 1/2 rho C_L (pi d^2/4)(u_top^2 - u_bottom^2), the along-bed water velocity relative to the grain above its top and below its bottom (the bed's 0 where no water is below it; Wiberg & Smith 1985: 0.2); 0 switches lift off."),
  owned(coupling::key::sediment_rejoin_distance, K::Number, "1.0", "dem mode: a grain may rejoin the bed only once it has been this far (in spacings = d) from where it left the bed or was released, or ..."),
  owned(coupling::key::sediment_rejoin_time, K::Number, "0", "dem mode: ... or once it has been a moving grain this long (s); 0 = the distance alone (the default: a grain that never leaves its pocket stays a resting grain, sand on the sand surface; a slumped hole comes to rest). 1 = the fallback of earlier versions (an in-pocket grain rejoins after 1 s and a slumped hole keeps failing a little). Both 0: any grain at rest on the bed rejoins it."),
  KeySpec{"sediment.rheology", K::String, "-", "\"newtonian\"", {}, core::choices<coupling::kRheologyNames>, "pickup mode: what holds the heavy sediment particles at rest. newtonian = nothing: a heavy liquid with the water's viscosity, which holds no slope (the paper); repose = sediment slower than hold_speed that touches the sand is held by hold_viscosity among itself and against the bed, except in the top layer of a column that stands steeper than the slope check allows (erosion.repose_angle), where it slides on, and where the water around it flows at erosion.shear_velocity or faster, which carries it on (docs/theory.md, Sediment that holds a slope)."},
  owned(coupling::key::sediment_hold_viscosity, K::Number, "10.0", "pickup mode, rheology = repose: viscosity that holds resting sediment, applied implicitly (stable at any value); larger holds with less creep."),
  owned(coupling::key::sediment_hold_speed, K::Number, "0.5", "pickup mode, rheology = repose: sediment on the sand slower than this is held (where the slope stands); on the slumping hole 0.1 gave flanks of 22-27 deg, 0.3 of 26-31, 0.5 of 28-31 and 1.0 of 28-40 against a repose angle of 32 (docs/validation.md)."),
  owned(fluid::key::sediment_density, K::Number, "2650.0", "Grain density rho_s: density of sediment particles (kind 3) in the momentum equation. Grain diameter d = particles.spacing."),

  KeySpec{"sediment_box[].min", K::Vector, "m", "", {}, "", "Lower corner of a box of sediment grains (kind 3, d = spacing) released at rest at t = 0, on the cell-centred lattice like water; heavy MPS particles in pickup mode, DEM grains in dem mode."},
  KeySpec{"sediment_box[].max", K::Vector, "m", "", {}, "", "Upper corner of the sediment box."},
  KeySpec{"sediment_box[].stride", K::Integer, "-", "1", core::closed(1, 10), "", "A grain on every stride-th lattice site in each direction (the sites between stay water): 1 = a dense block, 2 = grains two spacings apart."},

  KeySpec{"erosion.enabled", K::Boolean, "-", "true", {}, "", "Apply the pick-up rules to the movable bed; false keeps it as a fixed (still measured) bed."},
  KeySpec{"erosion.start_time", K::Number, "s", "0", core::at_least(0), "", "The pick-up rules neither sample the flow nor fire before this time: a spin-up that keeps the start-up transient of water released at rest out of the bed."},
  owned(coupling::key::erosion_shear_velocity, K::Number, "0.8", "u_bcr of the shear pick-up rule, eq. (9) (Lane 1955)."),
  owned(coupling::key::erosion_impact_velocity, K::Number, "0.9", "v_bcr of the impact pick-up rule, eqs. (11)-(12) (Gotoh et al. 2002)."),
  KeySpec{"erosion.window", K::String, "-", "\"time\"", {}, core::choices<coupling::kWindowModeNames>, "What the averaging windows of eqs. (10)-(11) span: time = shear_window and impact_window seconds of simulated time, sampled every sample_interval s whatever the MPS step (the picks do not depend on time.courant); steps = the last shear_steps + 1 and impact_steps + 1 MPS steps, one sample per step (the paper's literal form)."},
  owned(coupling::key::erosion_shear_steps, K::Integer, "50", "steps windows: N_k of the shear average, eq. (10): the mean of the last N_k + 1 MPS steps."),
  owned(coupling::key::erosion_impact_steps, K::Integer, "10", "steps windows: N_k of the normal-velocity average used by the impact rule."),
  owned(coupling::key::erosion_shear_window, K::Number, "0.025", "time windows: span T of the shear average, eq. (10): the mean of the samples from t - T to t (T / sample_interval + 1 of them, T rounded to whole intervals); the paper's N_k = 50 at the 5e-4 s step of the seawall case at l0 = 10 mm."),
  owned(coupling::key::erosion_impact_window, K::Number, "0.005", "time windows: span of the normal-velocity average used by the impact rule; the paper's N_k = 10 at 5e-4 s."),
  owned(coupling::key::erosion_sample_interval, K::Number, "5e-4", "time windows: the near-bed velocity is sampled at every multiple of this passed during a step, interpolated linearly between the step's start and end values; impact_difference = step compares means one sample apart."),
  owned(coupling::key::erosion_re_velocity, K::Number, "2.1", "Radius of the near-bed velocity average, eqs. (6)-(8): water particles within it count with weight 1."),
  owned(coupling::key::erosion_re_slope, K::Number, "2.1", "Radius of the least-squares slope fit through the surface bed particles."),
  owned(coupling::key::erosion_re_expose, K::Number, "2.1", "Reach r_e d of the re-exposure rule, eq. (13): bed dummies this close to a picked particle become surface particles."),
  KeySpec{"erosion.shear_speed", K::String, "-", "\"absolute\"", {}, core::choices<coupling::kShearSpeedNames>, "Eq. (9) compares |mean u_b| (absolute: flow either way along the bed) or the signed mean (signed: only flow towards +x along the bed)."},
  KeySpec{"erosion.impact_difference", K::String, "-", "\"window\"", {}, core::choices<coupling::kImpactDifferenceNames>, "Eq. (11): difference of the normal-velocity means of two consecutive windows of N_k + 1 steps (window), or of the running mean one MPS step apart (step, literal)."},
  KeySpec{"erosion.full_window", K::Boolean, "-", "true", {}, "", "A rule fires only once its whole averaging window has been sampled since the particle became surface."},
  KeySpec{"erosion.release_velocity", K::String, "-", "\"flow\"", {}, core::choices<coupling::kReleaseVelocityNames>, "Velocity of a picked particle: rest (zero, it was a wall particle) or flow (the mean near-bed water velocity)."},
  KeySpec{"erosion.normal", K::String, "-", "\"water\"", {}, core::choices<coupling::kBedNormalNames>, "Orientation of the bed normal of eqs. (6)-(7): water = the side of the fitted line away from the bed particles around (right on vertical and overhanging faces); up = always the upward side (the paper's level-bed reading)."},
  KeySpec{"erosion.slump", K::Boolean, "-", "true", {}, "", "Slope failure: every slump_interval the sand surface is read at each bed column, and a column that stands above the repose cones (slope tan(repose_angle)) raised from the columns within 5 spacings, by more than one lattice step allows, loses bed particles as a pick releases them (slump_release says which); false = the paper's bed, which never slumps."},
  owned(coupling::key::erosion_repose_angle, K::Number, "32.0", "Angle of repose of the bed sand for the slope check; default from the DEM heap (31.8 deg, docs/dem.md)."),
  owned(coupling::key::erosion_slump_interval, K::Number, "0.05", "Time between slope checks (about the time a grain takes to fall one diameter from rest in water)."),
  KeySpec{"erosion.slump_release", K::String, "-", "\"wedge\"", {}, core::choices<coupling::kSlumpReleaseNames>, "What a column that stands above the repose cones loses at one slope check: wedge = every particle of it whose top stands above its cone at the check's reading, top down, at once (the failing wedge moves as one: flanks near repose; with sediment.rejoin_time = 0 a dem hole comes to rest); top = its highest surface bed particle only, one per column per check (the rule before wedge: a steep face's grains land in the nests of its lattice steps, and in dem mode the flanks scatter widely about a mean above repose; docs/validation.md, Slopes that slump)."},
  owned(coupling::key::erosion_slump_speed, K::Number, "0.2", "Speed at which a particle released by the slope check starts down the repose slope (a square-stacked grain is in frictional equilibrium even on a cliff; released at rest a DEM grain would rejoin the bed where it was): about sqrt(2 g' d sin(repose)) with g' = g (s - 1)/(s + 0.5), the speed after sliding one diameter."),

  KeySpec{"probe[].name", K::String, "-", "", {}, "", "Column name in series.csv."},
  KeySpec{"probe[].type", K::String, "-", "", {}, core::choices<coupling::kProbeTypeNames>, "front: max x of water minus origin; sediment_w, sediment_z: mean vertical velocity (m/s, negative downward) and mean height (m) of the moving sediment grains (kind 3) inside [min, max]; height: max y of water in [min.x, max.x] minus origin; mean_pressure: mean pressure of water inside [min, max]; wall_pressure: mean pressure of the wall-surface particles inside [min, max] (a pressure gauge on a wall: the box spans its face; a run warns at the start about a box that holds none, which reads 0); scour_depth: max over bed columns in [min.x, max.x] of reference minus the current sand surface z_sand (>= 0; bed and resting sediment alike, bed_profile.*); scour_depth_bed: the same on z_bed, the top of the bed particles (never picked, or resettled); bed_volume: area under the sand surface over the columns in [min.x, max.x] (m2 in 2D); bed_volume_bed: the particles still in the bed there, spacing^2 each; discharge: unit discharge of the water inside [min, max], sum of u_x spacing^D over the band width max.x - min.x (m2/s in 2D). Cases with a [[bed]] get scour_depth_max, scour_depth_bed and bed_volume probes over the whole bed unless they name their own."},
  KeySpec{"probe[].min", K::Vector, "m", "auto", {}, "", "Region lower corner (height: x band; mean_pressure, wall_pressure: box). Default: no bound."},
  KeySpec{"probe[].max", K::Vector, "m", "auto", {}, "", "Region upper corner. Default: no bound."},
  KeySpec{"probe[].origin", K::Number, "m", "0.0", {}, "", "front: x from which the distance is measured; height: base level."},
  KeySpec{"probe[].min_pnd_ratio", K::Number, "-", "0.5", core::closed(0, 1), "", "front, height: ignore water particles with n < ratio n0 (spray)."},

  KeySpec{"wall[].remove_at", K::Number, "s", "auto", core::at_least(0), "", "Dry granular cases: time after t = 0 at which this single-segment wall (a gate) is removed; default never."},
  KeySpec{"time.settle", K::Number, "s", "0.0", core::closed(0, 100), "", "Dry granular cases: time simulated before t = 0 for the grains to settle (not written)."},
  owned(sediment::key::grains_diameter, K::Number, "auto", "Dry granular cases (the [grains] table makes a case dry): mean grain diameter d; default particles.spacing."),
  owned(sediment::key::grains_density, K::Number, "2650.0", "Grain density rho_s."),
  owned(sediment::key::grains_polydispersity, K::Number, "0.15", "Diameters drawn uniformly in d (1 +- p)."),
  KeySpec{"grains.seed", K::Integer, "-", "1", core::closed(0, 1e15), "", "Seed of the random diameters, jitter and pour positions."},
  KeySpec{"grains.rough_floor", K::Boolean, "-", "true", {}, "", "A row of fixed grains on every tank floor (a rough base)."},
  owned(sediment::key::contact_restitution, K::Number, "0.5", "Normal coefficient of restitution e of the linear spring-dashpot (dry cases and dem mode)."),
  owned(sediment::key::contact_friction, K::Number, "0.5", "Coulomb sliding friction mu."),
  owned(sediment::key::contact_rolling_friction, K::Number, "0.5", "Rolling friction mu_r of the rolling-resistance law (docs/dem.md)."),
  owned(sediment::key::contact_rolling_damping, K::Number, "0.3", "Rolling damping, fraction of critical."),
  owned(sediment::key::contact_stiffness_ratio, K::Number, "0.2857142857142857", "Tangential over normal stiffness k_t/k_n."),
  owned(sediment::key::contact_dt_fraction, K::Number, "50.0", "DEM time step = contact duration / dt_fraction."),
  owned(sediment::key::contact_max_overlap, K::Number, "0.05", "Softened stiffness: overlap of a head-on impact at impact_velocity, as a fraction of d."),
  owned(sediment::key::contact_impact_velocity, K::Number, "1.0", "Impact speed that sets the softened stiffness."),
  KeySpec{"grain_box[].min", K::Vector, "m", "", {}, "", "Lower corner of a box filled with grains (hexagonal lattice)."},
  KeySpec{"grain_box[].max", K::Vector, "m", "", {}, "", "Upper corner of the grain box."},
  owned(sediment::key::grain_box_gap, K::Number, "0.1", "Extra lattice spacing, fraction of the largest diameter."),
  owned(sediment::key::grain_box_jitter, K::Number, "0.05", "Random offset, fraction of the lattice spacing."),
  KeySpec{"pour.centre", K::Vector, "m", "", {}, "", "Centre of the pouring slot (its height is the release height)."},
  owned(sediment::key::pour_width, K::Number, "0.05", "Slot width."),
  owned(sediment::key::pour_rate, K::Number, "200.0", "Grains released per second."),
  KeySpec{"pour.count", K::Integer, "-", "1000", core::closed(1, 1e7), "", "Grains to pour."},
  owned(sediment::key::pour_speed, K::Number, "0.5", "Downward speed at release."),
  KeySpec{"pour.above_heap", K::Number, "m", "0.0", core::at_least(0), "", "If > 0 the release height follows the heap top plus this."},
  KeySpec{"grain_probe[].name", K::String, "-", "", {}, "", "Column name in series.csv (dry cases)."},
  KeySpec{"grain_probe[].type", K::String, "-", "", {}, core::choices<kGrainProbeTypeNames>, "repose_angle: heap flank angle (deg, least-squares fit of each flank, mean of both); front: farthest grain from origin (m); height: highest grain top above origin (m); moving: grains faster than 1 cm/s."},
  KeySpec{"grain_probe[].max_gap", K::Number, "m", "auto", core::at_least(0), "", "front: grains separated from the deposit by a gap wider than this are ignored (bouncing grains); default 2 grains.diameter, 0 = none."},
  KeySpec{"grain_probe[].origin", K::Number, "m", "0.0", {}, "", "front: x of the reference wall; repose_angle, height: floor level."},
  KeySpec{"output.snapshot_interval", K::Number, "s", "0.05", core::above(0), "", "Simulated time between particle snapshots."},
  KeySpec{"output.series_interval", K::Number, "s", "0.01", core::above(0), "", "Simulated time between rows of series.csv."},
  KeySpec{"output.progress_interval", K::Number, "s", "1.0", core::above(0), "", "Wall time between progress lines when stderr is not a terminal."},
  KeySpec{"output.checkpoint_interval", K::Number, "s", "0.0", core::at_least(0), "", "Simulated time between restart checkpoints (checkpoint.h5, scour run --resume); 0: one with every snapshot. A checkpoint is also written at the end, on SIGINT/SIGTERM and, with the last good state, when the run becomes unstable."},
  KeySpec{"output.checkpoint_wall_interval", K::Number, "s", "30.0", core::at_least(0), "", "Wall-clock time that must have passed since the last checkpoint before the next periodic one (output.checkpoint_interval) is written; the due ones in between are skipped. 0: every one is written. Keeps checkpoints of short or fast runs from costing run time; a hard kill or a crash loses at most this much computing or the time between two due checkpoints, whichever is longer; the checkpoints at the end, at --stop-at, on SIGINT/SIGTERM and on an instability are always written."},
};
// clang-format on
}  // namespace

std::span<const KeySpec> case_keys() { return kKeys; }

const KeySpec* find_key(std::string_view key) {
  for (const auto& k : kKeys)
    if (k.key == key) return &k;
  return nullptr;
}

}  // namespace scour::scene
