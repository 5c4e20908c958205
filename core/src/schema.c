/* The core's INI schemas. docs/config.md is generated from these and from the
 * plugins' own schemas (`mpsfsi describe --markdown`). */
#include "schema.h"

#define NOLIM (MPS_PARAM_NO_MIN | MPS_PARAM_NO_MAX)

const mps_param mps_schema_simulation[] = {
    {"end_time", MPS_PARAM_REAL, NULL, 0, 1e6, MPS_PARAM_REQUIRED | MPS_PARAM_MIN_OPEN, NULL, 0, "s",
     "Physical time at which the run stops."},
    {"spacing", MPS_PARAM_REAL, NULL, 0, 10, MPS_PARAM_REQUIRED | MPS_PARAM_MIN_OPEN, NULL, 0, "m",
     "Particle diameter d0: the scene's resolution. Every body is sampled at this spacing unless it sets its own."},
    {"dt_max", MPS_PARAM_REAL, "1e-3", 0, 10, MPS_PARAM_MIN_OPEN, NULL, 0, "s",
     "Largest outer time step, whatever the plugins allow."},
    {"dt_min", MPS_PARAM_REAL, "1e-10", 0, 1, MPS_PARAM_MIN_OPEN, NULL, 0, "s",
     "A plugin limit below this stops the run as a numerical failure (the step has collapsed)."},
    {"domain", MPS_PARAM_VEC, NULL, 0, 0, NOLIM, NULL, 4, "m",
     "xmin ymin xmax ymax: a particle leaving this box stops the run (exit 1). Default: the scene's bounding box grown on every side by half its larger extent plus 10 spacings."},
    {"reorder_every", MPS_PARAM_INT, "50", 0, 1000000, 0, NULL, 0, "",
     "Reorder fluid particles by cell every N steps for memory locality (0: never)."},
    {"threads", MPS_PARAM_INT, "0", 0, 1024, 0, NULL, 0, "",
     "OpenMP threads (0: OpenMP's default). Results are identical whatever the count."},
    {"adapt_threads", MPS_PARAM_BOOL, "true", 0, 0, NOLIM, NULL, 0, NULL,
     "With spinning OpenMP waits (the mpsfsi program's default unless OMP_WAIT_POLICY=passive), use fewer threads while other jobs compete for the cores (the threads' run-queue delay over 0.1 s windows) and the configured count again once cores are idle; summary.json counts the changes. Results are identical whatever the count. false: keep the count."},
    {"max_steps", MPS_PARAM_INT, "0", 0, 2000000000, 0, NULL, 0, "",
     "Stop after this many steps even if end_time is not reached (0: no limit)."},
    {0}};

const mps_param mps_schema_plugins[] = {
    {"path", MPS_PARAM_STRING, "", 0, 0, NOLIM, NULL, 0, NULL,
     "Extra plugin folders, separated by ':', searched before MPSFSI_PLUGIN_PATH and the built-in folder. Relative paths are relative to the INI file."},
    {0}};

const mps_param mps_schema_output[] = {
    {"dir", MPS_PARAM_STRING, "", 0, 0, NOLIM, NULL, 0, NULL,
     "Output folder (default: out/SCENE where SCENE is the INI file's base name; --out overrides)."},
    {"every", MPS_PARAM_REAL, "0", 0, 1e6, 0, NULL, 0, "s",
     "Snapshot interval in physical time (0: 20 snapshots over the run)."},
    {"fields", MPS_PARAM_STRING, "vel role body pressure", 0, 0, NOLIM, NULL, 0, NULL,
     "Fields written to snapshots besides positions, separated by spaces, or 'all'. Names no loaded plugin creates (e.g. pressure in a scene without fluid) are skipped: a scene has only the fields of the effects it names."},
    {"snapshots", MPS_PARAM_BOOL, "true", 0, 0, NOLIM, NULL, 0, NULL,
     "Write VTP snapshots and the .pvd collection."},
    {"probe_every", MPS_PARAM_REAL, "0", 0, 1e6, 0, NULL, 0, "s",
     "Probe sampling interval (0: every step)."},
    {"checkpoint_every", MPS_PARAM_REAL, "0", 0, 1e6, 0, NULL, 0, "s",
     "Checkpoint interval in physical time (0: only at the end of the run and on SIGINT/SIGTERM)."},
    {0}};

const mps_param mps_schema_body[] = {
    {"role", MPS_PARAM_CHOICE, NULL, 0, 0, MPS_PARAM_REQUIRED, "fluid|wall|solid", 0, NULL,
     "What the particles are: fluid, wall (with dummy layers behind), or solid (structure)."},
    {"shape", MPS_PARAM_CHOICE, NULL, 0, 0, MPS_PARAM_REQUIRED, "rectangle|tank|plate|wedge|polyline|csv", 0, NULL,
     "Geometry primitive: filled rectangle, open tank (walls + dummies), plate/beam at an angle, symmetric wedge of two plates, polyline wall, or a particle CSV file."},
    {"origin", MPS_PARAM_VEC, "0 0", 0, 0, NOLIM, NULL, 2, "m",
     "rectangle: lower-left corner of the filled region; tank: lower-left inner corner (floor top, left wall face)."},
    {"size", MPS_PARAM_VEC, "0 0", 0, 1e4, 0, NULL, 2, "m",
     "rectangle: width height of the filled region; tank: inner width and height."},
    {"wall_layers", MPS_PARAM_INT, "1", 1, 10, 0, NULL, 0, "",
     "tank/polyline: layers of wall particles (pressure unknowns)."},
    {"dummy_layers", MPS_PARAM_INT, "2", 0, 10, 0, NULL, 0, "",
     "tank/polyline: layers of dummy particles behind the wall layers (number density only)."},
    {"start", MPS_PARAM_VEC, "0 0", 0, 0, NOLIM, NULL, 2, "m",
     "plate: the plate's root corner (on its lower face)."},
    {"length", MPS_PARAM_REAL, "0", 0, 1e4, 0, NULL, 0, "m", "plate: length along its axis."},
    {"thickness", MPS_PARAM_REAL, "0", 0, 1e4, 0, NULL, 0, "m", "plate/wedge: thickness."},
    {"angle", MPS_PARAM_REAL, "0", -360, 360, 0, NULL, 0, "deg", "plate: angle of the axis to the x axis."},
    {"keel", MPS_PARAM_VEC, "0 0", 0, 0, NOLIM, NULL, 2, "m", "wedge: keel point (lowest point of the wetted faces)."},
    {"deadrise", MPS_PARAM_REAL, "10", 0, 80, 0, NULL, 0, "deg", "wedge: deadrise angle."},
    {"half_width", MPS_PARAM_REAL, "0", 0, 1e4, 0, NULL, 0, "m", "wedge: horizontal extent of each half."},
    {"cutout", MPS_PARAM_VEC, "", 0, 0, NOLIM, NULL, 0, "m",
     "rectangle: xmin ymin xmax ymax of a box left empty (particles with centres inside are not made), for another "
     "body to fill, e.g. a finer fluid block (refine). Default: none."},
    {"points", MPS_PARAM_VEC, "", 0, 0, NOLIM, NULL, 0, "m",
     "polyline: x0 y0 x1 y1 ... ; wall layers are laid on the right of the direction of travel."},
    {"file", MPS_PARAM_STRING, "", 0, 0, NOLIM, NULL, 0, NULL,
     "csv: particle file with header x,y[,vx,vy] (relative to the INI file)."},
    {"velocity", MPS_PARAM_VEC, "0 0", 0, 0, NOLIM, NULL, 2, "m/s", "Initial velocity."},
    {"velocity_profile", MPS_PARAM_STRING, "", 0, 0, NOLIM, NULL, 0, NULL,
     "Initial velocity from a profile a loaded plugin provides (overrides velocity)."},
    {"rho", MPS_PARAM_REAL, "1000", 0, 1e6, MPS_PARAM_MIN_OPEN, NULL, 0, "kg/m^3", "Density; mass = rho d^2 per unit width."},
    {"spacing", MPS_PARAM_REAL, "0", 0, 10, 0, NULL, 0, "m",
     "This body's particle diameter (0: [simulation] spacing). Multi-resolution scenes use it."},
    {"refine", MPS_PARAM_INT, "1", 1, 16, 0, NULL, 0, NULL,
     "This body's particle diameter as [simulation] spacing / refine, so that a locally refined body follows "
     "the scene's resolution when spacing is changed (e.g. by --set). Not with spacing."},
    {0}};

const mps_param mps_schema_group[] = {
    {"body", MPS_PARAM_STRING, NULL, 0, 0, MPS_PARAM_REQUIRED, NULL, 0, NULL, "Body whose particles are selected (a wall or solid body)."},
    {"region", MPS_PARAM_VEC, NULL, 0, 0, MPS_PARAM_REQUIRED | NOLIM, NULL, 4, "m",
     "xmin ymin xmax ymax: particles of the body with centres inside are in the group (must select at least one)."},
    {"angle", MPS_PARAM_REAL, "0", -360, 360, 0, NULL, 0, "deg",
     "The region is a box in axes turned counter-clockwise by this angle about the origin: a particle at (x, y) is in the group if (x cos a + y sin a, -x sin a + y cos a) lies in it. For a box along a sloping plate, e.g. the particle columns at the end of a wedge's face (configs/elastic_wedge.ini)."},
    {0}};

const mps_param mps_schema_probe[] = {
    {"type", MPS_PARAM_CHOICE, NULL, 0, 0, MPS_PARAM_REQUIRED, "pressure|point|force|front|field", 0, NULL,
     "pressure: kernel-interpolated pressure at a point; point: displacement/velocity of the particle nearest to 'at' at t = 0; force: total force on a body; front: largest x (along 'direction') of a fluid body; field: interpolated value of any real field."},
    {"at", MPS_PARAM_VEC, "0 0", 0, 0, NOLIM, NULL, 2, "m", "pressure/point/field: the probe location (must be inside the domain)."},
    {"body", MPS_PARAM_STRING, "", 0, 0, NOLIM, NULL, 0, NULL, "point/force/front: the body (point: default any non-fluid body)."},
    {"quantity", MPS_PARAM_CHOICE, "disp_y", 0, 0, 0, "disp_x|disp_y|vel_x|vel_y|x|y", 0, NULL, "point: what to record."},
    {"component", MPS_PARAM_CHOICE, "y", 0, 0, 0, "x|y", 0, NULL, "force: component (force per unit width, N/m)."},
    {"field", MPS_PARAM_STRING, "pressure", 0, 0, NOLIM, NULL, 0, NULL, "field: the real field interpolated (first component); force: the 2-component acceleration field summed as m a (default acc_fluid, the coupling's load)."},
    {"radius", MPS_PARAM_REAL, "0", 0, 10, 0, NULL, 0, "m", "pressure/field: interpolation radius (0: 2.1 d0)."},
    {"from", MPS_PARAM_CHOICE, "fluid", 0, 0, 0, "fluid|all", 0, NULL,
     "pressure/field: interpolate from fluid particles only, or from every particle carrying the field (walls too)."},
    {"direction", MPS_PARAM_VEC, "1 0", 0, 0, NOLIM, NULL, 2, "", "front: direction along which the front is measured."},
    {"min_neighbours", MPS_PARAM_INT, "3", 0, 100, 0, NULL, 0, "", "front: particles with fewer same-body neighbours (isolated drops) are ignored."},
    {"scale", MPS_PARAM_REAL, "1", 0, 0, NOLIM, NULL, 0, "", "Multiply the recorded value by this (e.g. -1 to flip a sign convention)."},
    {0}};

const mps_param mps_schema_role_type[] = {
    {"type", MPS_PARAM_STRING, NULL, 0, 0, MPS_PARAM_REQUIRED, NULL, 0, NULL,
     "Which plugin plays this role (KIND_TYPE.so); `mpsfsi plugins` lists them."},
    {0}};

const mps_param mps_schema_effect_type[] = {
    {"type", MPS_PARAM_STRING, "", 0, 0, NOLIM, NULL, 0, NULL,
     "Which effect plugin (default: the NAME of [effect.NAME]); `mpsfsi plugins` lists them."},
    {0}};

const mps_role_section mps_role_sections[] = {
    {"fluid", "fluid"},      {"solid", "solid"},       {"solid.integrator", "integrator"},
    {"coupling", "coupling"}, {"refinement", "refine"}, {"effect.*", "effect"},
};
const size_t mps_role_section_count = sizeof mps_role_sections / sizeof mps_role_sections[0];
