// The MuJoCo side of `insideout bench --vs-mujoco`: our simulator's jobs timed in a pure C loop
// over MuJoCo's C API (the libmujoco of the pinned PyPI wheel), so that no Python call is
// counted against MuJoCo. run.py builds and runs it; README.md says what each figure means.
//
// usage: bench SCENE_NORANGERS.xml SCENE_RANGERS.xml WORKLOAD.bin STEPS REPS SECONDS_PER_REP
//
// WORKLOAD.bin: STEPS rows of 2*nu + 3 little-endian float64, one per 2 ms physics step, recorded
// from our env by `insideout bench`: the commanded joint targets (nu), the servo set points
// (nu: the targets led by the velocity feed-forward our servos apply) and the person's capsule
// centre (3). Both simulators so follow the same trajectories.
//
// Prints one JSON object: {"mujoco_version", "steps", "reps", "figures": {name: {median, min,
// max, n, unit}}, "scene_check": {...}}. The figure names are the names of ours in
// `insideout bench` that each is compared with.

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h>

#define MAX_REPS 64
#define MAX_SENSORS 64
#define MAX_RAYS 64
// Physics steps per sensor frame: our default 30 ms sensor period over the 2 ms step.
#define SUBSTEPS 15

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void die(const char* what) {
  fprintf(stderr, "bench: %s\n", what);
  exit(1);
}

static mjModel* load(const char* path) {
  char err[1000];
  mjModel* m = mj_loadXML(path, NULL, err, sizeof err);
  if (!m) {
    fprintf(stderr, "bench: loading %s: %s\n", path, err);
    exit(1);
  }
  return m;
}

// The scene as the jobs see it: the workload, the rangers' sites and the cone pattern.
typedef struct {
  const double* rows;
  int steps, stride, nu;
  int nsensor, site[MAX_SENSORS], body[MAX_SENSORS];
  int nray;
  double pattern[MAX_RAYS][3];  // sensor frame: z is the centre ray
  double max_range;
} Scene;

static const double* row_q(const Scene* s, int i) { return s->rows + (size_t)i * s->stride; }
static const double* row_ctrl(const Scene* s, int i) { return row_q(s, i) + s->nu; }
static const double* row_human(const Scene* s, int i) { return row_q(s, i) + 2 * s->nu; }

static void scene_init(Scene* s, const mjModel* m, const double* rows, int steps) {
  s->rows = rows;
  s->steps = steps;
  s->nu = m->nu;
  s->stride = 2 * m->nu + 3;
  s->nsensor = 0;
  for (int i = 0; i < m->nsite; i++) {
    const char* name = mj_id2name(m, mjOBJ_SITE, i);
    if (name && !strncmp(name, "tof_", 4)) {
      if (s->nsensor == MAX_SENSORS) die("too many tof_ sites");
      s->site[s->nsensor] = i;
      s->body[s->nsensor] = m->site_bodyid[i];
      s->nsensor++;
    }
  }
  int p = mj_name2id(m, mjOBJ_NUMERIC, "tof_pattern");
  int r = mj_name2id(m, mjOBJ_NUMERIC, "tof_max_range");
  if (p < 0 || r < 0 || m->numeric_size[p] % 3 || m->numeric_size[p] / 3 > MAX_RAYS)
    die("the scene lacks the numerics tof_pattern (3 per ray) and tof_max_range");
  s->nray = m->numeric_size[p] / 3;
  memcpy(s->pattern, m->numeric_data + m->numeric_adr[p], sizeof(double) * 3 * s->nray);
  s->max_range = m->numeric_data[m->numeric_adr[r]];
}

static void reset(const mjModel* m, mjData* d) {
  mj_resetDataKeyframe(m, d, 0);
  mj_forward(m, d);
}

static void apply_step(const Scene* s, mjData* d, int i) {
  memcpy(d->ctrl, row_ctrl(s, i), sizeof(double) * s->nu);
  memcpy(d->mocap_pos, row_human(s, i), sizeof(double) * 3);
}

// Sensor k's nearest return among its first `nray` cone rays (-1: none within range), and in
// `geom` the geom it hit. The poses are those of MuJoCo's last position stage: after mj_step,
// of the state at the start of that step (MuJoCo's own sensor timing, 2 ms behind the
// integrated state; the work is the same).
static double cast(const mjModel* m, const mjData* d, const Scene* s, int k, int nray, int* geom) {
  const double* x = d->site_xmat + 9 * s->site[k];
  const double* o = d->site_xpos + 3 * s->site[k];
  double best = -1;
  *geom = -1;
  for (int c = 0; c < nray; c++) {
    const double* r = s->pattern[c];
    double v[3];
    for (int i = 0; i < 3; i++) v[i] = x[3 * i] * r[0] + x[3 * i + 1] * r[1] + x[3 * i + 2] * r[2];
    int g;
    double dist = mj_ray(m, d, o, v, NULL, 1, s->body[k], &g, NULL);
    if (dist >= 0 && dist <= s->max_range && (best < 0 || dist < best)) {
      best = dist;
      *geom = g;
    }
  }
  return best;
}

static double sink;  // every result feeds it, so that no job can be optimised away

// One timed pass of a job from the start state; returns seconds and adds its units of work
// (steps, frames or rays) to *units. `job`: 0 physics steps, 1 physics + rangefinders,
// 2..5 frames (dynamic 48x1, dynamic 48x9, kinematic 48x1, kinematic 48x9), 6 single rays.
static double pass(int job, const mjModel* m, mjData* d, const Scene* s, double* units) {
  reset(m, d);
  int geom;
  double t0 = now();
  if (job <= 1) {
    for (int i = 0; i < s->steps; i++) {
      apply_step(s, d, i);
      mj_step(m, d);
    }
    if (job == 1) sink += d->sensordata[0];
    *units += s->steps;
  } else if (job <= 5) {
    int kinematic = job >= 4, nray = (job % 2) ? s->nray : 1, frames = s->steps / SUBSTEPS;
    for (int f = 0; f < frames; f++) {
      if (kinematic) {
        // Ours poses the links at the commanded targets once per frame; so does this.
        int i = f * SUBSTEPS + SUBSTEPS - 1;
        memcpy(d->qpos, row_q(s, i), sizeof(double) * s->nu);
        memcpy(d->mocap_pos, row_human(s, i), sizeof(double) * 3);
        mj_kinematics(m, d);
      } else {
        for (int k = 0; k < SUBSTEPS; k++) {
          apply_step(s, d, f * SUBSTEPS + k);
          mj_step(m, d);
        }
      }
      for (int k = 0; k < s->nsensor; k++) sink += cast(m, d, s, k, nray, &geom);
    }
    *units += frames;
  } else {
    const int rounds = 2000;
    for (int r = 0; r < rounds; r++)
      for (int k = 0; k < s->nsensor; k++) sink += cast(m, d, s, k, 1, &geom);
    *units += (double)rounds * s->nsensor;
  }
  return now() - t0;
}

// One repetition of a job: passes until `seconds` of timing, so that a fast job is not timed
// over a few milliseconds. Returns units per second.
static double rate(int job, const mjModel* m, mjData* d, const Scene* s, double seconds) {
  double t = 0, units = 0;
  do t += pass(job, m, d, s, &units);
  while (t < seconds);
  return units / t;
}

static int cmp(const void* a, const void* b) {
  double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

static void report(const char* name, double* v, int n, double scale, const char* unit, int last) {
  for (int i = 0; i < n; i++) v[i] *= scale;
  qsort(v, n, sizeof(double), cmp);
  double median = (n % 2) ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  printf("    \"%s\": {\"median\": %.6g, \"min\": %.6g, \"max\": %.6g, \"n\": %d, \"unit\": \"%s\"}%s\n",
         name, median, v[0], v[n - 1], n, unit, last ? "" : ",");
}

// Untimed: the returns and person returns per step of the 48 centre rays cast after each
// physics step (the positions brought up to the integrated state first, as ours casts), and
// how closely MuJoCo's arm tracks the commanded targets: what `insideout bench` measures on
// ours over the same workload, to show that both simulate the same scene.
static void scene_check(const mjModel* m, mjData* d, const Scene* s, double out[3]) {
  int human = mj_name2id(m, mjOBJ_GEOM, "human"), geom;
  double returns = 0, person = 0, err = 0;
  reset(m, d);
  for (int i = 0; i < s->steps; i++) {
    apply_step(s, d, i);
    mj_step(m, d);
    mj_kinematics(m, d);
    for (int k = 0; k < s->nsensor; k++) {
      double dist = cast(m, d, s, k, 1, &geom);
      returns += dist >= 0;
      person += dist >= 0 && geom == human;
    }
    for (int j = 0; j < s->nu; j++) err += fabs(d->qpos[j] - row_q(s, i)[j]);
  }
  out[0] = returns / s->steps;
  out[1] = person / s->steps;
  out[2] = err / ((double)s->steps * s->nu);
}

int main(int argc, char** argv) {
  if (argc != 7) {
    fprintf(stderr, "usage: %s SCENE_NORANGERS.xml SCENE_RANGERS.xml WORKLOAD.bin STEPS REPS SECONDS_PER_REP\n",
            argv[0]);
    return 2;
  }
  mjModel* plain = load(argv[1]);
  mjModel* rangers = load(argv[2]);
  int steps = atoi(argv[4]), reps = atoi(argv[5]);
  double seconds = atof(argv[6]);
  if (steps < SUBSTEPS || reps < 1 || reps > MAX_REPS || !(seconds > 0)) die("bad STEPS, REPS or SECONDS_PER_REP");
  int stride = 2 * plain->nu + 3;
  double* rows = malloc(sizeof(double) * (size_t)steps * stride);
  FILE* f = fopen(argv[3], "rb");
  if (!rows || !f || fread(rows, sizeof(double) * stride, steps, f) != (size_t)steps)
    die("cannot read STEPS rows of 2*nu+3 float64 from WORKLOAD.bin");
  fclose(f);
  Scene s;
  scene_init(&s, plain, rows, steps);
  mjData* dp = mj_makeData(plain);
  mjData* dr = mj_makeData(rangers);

  double check[3];
  scene_check(plain, dp, &s, check);  // also the warm-up

  // Jobs in turn within each repetition, so that a busy spell of the shared machine falls on
  // all of them rather than on one.
  enum { JOBS = 7 };
  static const char* names[JOBS] = {
      "physics_steps_per_s",         "physics_rays_steps_per_s",    "frames_per_s_dynamic_48x1",
      "frames_per_s_dynamic_48x9",   "frames_per_s_kinematic_48x1", "frames_per_s_kinematic_48x9",
      "ray_single_ns"};
  double v[JOBS][MAX_REPS];
  for (int r = 0; r < reps; r++)
    for (int j = 0; j < JOBS; j++)
      v[j][r] = j == 1 ? rate(j, rangers, dr, &s, seconds) : rate(j, plain, dp, &s, seconds);
  printf("{\n  \"mujoco_version\": \"%s\", \"steps\": %d, \"reps\": %d, \"sensors\": %d, \"rays_per_sensor\": %d,\n",
         mj_versionString(), steps, reps, s.nsensor, s.nray);
  printf("  \"scene_check\": {\"returns_per_step\": %.6g, \"person_returns_per_step\": %.6g, "
         "\"mean_abs_tracking_error_rad\": %.6g},\n",
         check[0], check[1], check[2]);
  printf("  \"figures\": {\n");
  for (int j = 0; j < JOBS - 1; j++) report(names[j], v[j], reps, 1, j < 2 ? "steps/s" : "frames/s", 0);
  for (int r = 0; r < reps; r++) v[JOBS - 1][r] = 1 / v[JOBS - 1][r];
  report(names[JOBS - 1], v[JOBS - 1], reps, 1e9, "ns/ray", 1);
  printf("  }\n}\n");
  fprintf(stderr, "bench: sink %g\n", sink);
  mj_deleteData(dp);
  mj_deleteData(dr);
  mj_deleteModel(plain);
  mj_deleteModel(rangers);
  free(rows);
  return 0;
}
