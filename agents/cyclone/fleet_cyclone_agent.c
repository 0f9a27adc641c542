/* fleet_cyclone_agent: one simulated robot (double integrator) on Cyclone DDS's C API.
 *
 * The worked example of a third-party agent (docs/interop.md): it speaks the fleet's
 * wire protocol exactly as fleet_agent does (agents/agent_node.cpp), with the types
 * idlc generates from idl/FleetMsgs.idl, and nothing of this project's C++ code:
 *
 *   - topics fleet/agent_info (writes, once), fleet/agent_state (writes, every step),
 *     fleet/agent_command (reads), fleet/world (reads, only for the daemon's liveliness);
 *   - the QoS of service/dds/src/topics.cpp (listed in docs/interop.md);
 *   - lockstep (--lockstep) and real time, the latter with the coordinator's tick
 *     numbers, the sample phase lock and the committed plans of
 *     service/core/src/realtime/ (simulated_agent.cpp, sample_phase_lock.cpp,
 *     committed_future.cpp): a plan taken only at its anchor from the state it was
 *     computed for, its acceleration through its last step, then braking to rest;
 *     without fleet_agent's own wall check (that needs the polygons' geometry);
 *   - the double integrator of service/core/src/dynamics/double_integrator.cpp and
 *     geometry/disc_projection.cpp, operation for operation, so that a lockstep run is
 *     bit-identical to the in-process simulator (built with -ffp-contract=off);
 *   - the command reader receives every agent's commands (the daemon's writer-side
 *     filter is Fast DDS's own), and keeps only its own agent_id.
 *
 * Command line as fleet_agent's: --id ID --start X Y --radius R --max-accel A
 * --max-speed V --dt DT --domain D --watchdog S --lockstep --latency-out FILE.
 * Without CYCLONEDDS_URI it uses deploy/cyclonedds/local_host.xml (loopback only).
 * Exit codes: 0 clean stop (SIGINT/SIGTERM), 1 bad arguments, 2 DDS failure.
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "FleetMsgs.h"
#include "dds/dds.h"

/* ---- constants of the protocol (service/dds/include/fleet/dds/topics.hpp, realtime/) ---- */
#define NO_COMMAND_LAG 0xFFFFFFFFu    /* kNoCommandLag: braked on its own */
#define STATE_HISTORY 400             /* kAgentStateHistory */
#define STATE_LATE_JOINER_HISTORY 4000 /* kept for late-matched readers: 3 s of lockstep, 200 s of real time */
#define DAEMON_LIVELINESS_LEASE_S 2   /* kDaemonLivelinessLease */
#define TARGET_STATE_WAIT 0.003       /* kTargetStateWait, s */
#define MAX_CATCH_UP_STEPS 200        /* kMaxCatchUpSteps */
#define REALIGN_AFTER 3               /* SimulatedAgent::kRealignAfter */
#define REALIGN_BEYOND 8              /* SimulatedAgent::kRealignBeyond */
#define REPUBLISH_S 0.2               /* AgentNodeOptions::republish */
#define MATCH_TIMEOUT_S 30.0

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) {
  (void)sig;
  g_stop = 1;
}

/* ---- logging, in fleet_agent's pattern ---- */
static const char* g_id = "?";
static int g_level = 2; /* 0 trace, 1 debug, 2 info, 3 warn, 4 error */

static void log_at(int level, const char* fmt, ...) {
  static const char* names[] = {"trace", "debug", "info", "warning", "error"};
  if (level < g_level) return;
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  struct tm tm;
  localtime_r(&ts.tv_sec, &tm);
  char when[32];
  strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%S", &tm);
  fprintf(stderr, "%s.%03ld [agent %s] %s ", when, ts.tv_nsec / 1000000, g_id, names[level]);
  va_list ap;
  va_start(ap, fmt);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fputc('\n', stderr);
  fflush(stderr);
}

static double wall_clock(void) { /* std::chrono::steady_clock */
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the double integrator, as service/core: same operations, same order ---- */
typedef struct {
  double x, y;
} vec2;

static vec2 v2(double x, double y) {
  vec2 r = {x, y};
  return r;
}
static double sq_norm(vec2 a) { return a.x * a.x + a.y * a.y; } /* Eigen squaredNorm */
static double norm(vec2 a) { return sqrt(sq_norm(a)); }        /* Eigen norm */
static bool finite2(vec2 a) { return isfinite(a.x) && isfinite(a.y); }
static double min_d(double a, double b) { return b < a ? b : a; } /* std::min */
static double max_d(double a, double b) { return a < b ? b : a; } /* std::max */

typedef struct {
  vec2 position, velocity;
} agent_state;

/* integrate(): {p + v dt + 0.5 dt dt u, v + dt u} */
static agent_state integrate(agent_state s, vec2 u, double dt) {
  const double k = 0.5 * dt * dt;
  agent_state r;
  r.position = v2(s.position.x + s.velocity.x * dt + k * u.x, s.position.y + s.velocity.y * dt + k * u.y);
  r.velocity = v2(s.velocity.x + dt * u.x, s.velocity.y + dt * u.y);
  return r;
}

static vec2 clamp_to(vec2 u, double r) {
  const double n = norm(u);
  if (n > r) {
    const double s = r / n;
    return v2(u.x * s, u.y * s);
  }
  return u;
}

/* geometry/disc_projection.cpp: the point of {|u| <= alpha} and {|u - c| <= rho} nearest x. */
static vec2 project_two_discs(vec2 x, double alpha, vec2 c, double rho) {
  const double ka = alpha * (1.0 + 1e-13), kb = rho * (1.0 + 1e-13);
#define IN_A(q) (norm(q) <= ka)
#define IN_B(q) (norm(v2((q).x - c.x, (q).y - c.y)) <= kb)
  if (IN_A(x) && IN_B(x)) return x;
  const vec2 pa = clamp_to(x, alpha);
  if (IN_B(pa)) return pa;
  const vec2 d = clamp_to(v2(x.x - c.x, x.y - c.y), rho);
  const vec2 pb = v2(c.x + d.x, c.y + d.y);
  if (IN_A(pb)) return pb;
#undef IN_A
#undef IN_B
  const double dist = norm(c);
  if (dist <= 0.0) return rho < alpha ? pb : pa;
  const vec2 e = v2(c.x / dist, c.y / dist);
  if (dist >= alpha + rho) return v2(alpha * e.x, alpha * e.y);
  if (dist + min_d(alpha, rho) <= max_d(alpha, rho)) return rho < alpha ? pb : pa;
  const double x0 = (alpha * alpha - rho * rho + dist * dist) / (2.0 * dist);
  const double h = sqrt(max_d(0.0, alpha * alpha - x0 * x0));
  const vec2 perp = v2(-e.y, e.x);
  const vec2 q1 = v2(x0 * e.x + h * perp.x, x0 * e.y + h * perp.y);
  const vec2 q2 = v2(x0 * e.x - h * perp.x, x0 * e.y - h * perp.y);
  return sq_norm(v2(q2.x - x.x, q2.y - x.y)) < sq_norm(v2(q1.x - x.x, q1.y - x.y)) ? q2 : q1;
}

/* dynamics/double_integrator.cpp: what the agent executes whatever it is commanded. */
static vec2 within_limits(vec2 v, vec2 u, double alpha, double v_max, double dt) {
  alpha = max_d(alpha, 0.0);
  v_max = max_d(v_max, 0.0);
  const vec2 command = finite2(u) ? u : v2(0.0, 0.0);
  const double speed = norm(v);
  const double rounding = 1e-9;
  if (norm(command) <= alpha * (1.0 + rounding) &&
      norm(v2(v.x + command.x * dt, v.y + command.y * dt)) <= v_max * (1.0 + rounding))
    return command;
  if (speed <= v_max) {
    vec2 w = project_two_discs(command, alpha, v2(-v.x / dt, -v.y / dt), v_max / dt);
    if (norm(v2(v.x + w.x * dt, v.y + w.y * dt)) > v_max) {
      const double f = 1.0 - 1e-12;
      w = v2(w.x * f, w.y * f);
    }
    return w;
  }
  const double excess = (speed - v_max) / dt;
  const double m = -min_d(alpha, excess);
  return v2(m * v.x / speed, m * v.y / speed);
}

static vec2 braking_acceleration(vec2 v, double alpha, double dt) {
  const double speed = norm(v);
  if (speed <= 0.0) return v2(0.0, 0.0);
  if (speed <= alpha * dt) return v2(-v.x / dt, -v.y / dt);
  if (!isfinite(speed)) {
    const double big = max_d(fabs(v.x), fabs(v.y));
    const vec2 d = v2(v.x / big, v.y / big);
    const double n = norm(d);
    return v2(-alpha * d.x / n, -alpha * d.y / n);
  }
  return v2(-alpha * v.x / speed, -alpha * v.y / speed);
}

/* ---- realtime/committed_future.hpp, simulated_agent.cpp ---- */
#define MAX_BUFFERED 16         /* plans held for later anchors */
#define PLAN_STATE_TOLERANCE 1e-9 /* kPlanStateTolerance */

/* A plan: u on steps anchor .. last, then braking to rest. id 0, anchor 1, last 0: none. */
typedef struct {
  uint64_t id, anchor, last;
  vec2 u;
} plan;

typedef struct {
  plan p;
  agent_state expected;
  uint32_t numbering; /* of our ticks it was computed in */
  uint32_t term;      /* of the daemon that sent it */
} plan_command;

typedef struct {
  agent_state state;
  double max_accel, max_speed, dt;
  uint64_t tick;
  plan current;
  plan_command buffered[MAX_BUFFERED];
  int n_buffered;
  uint64_t heard_tick, heard_at;
  bool aligned;
  uint32_t numbering; /* renumberings so far */
  uint32_t term;      /* the highest daemon term received */
  int64_t offset;
  int same_offset;
} sim_agent;

typedef enum { RECEIPT_TAKEN, RECEIPT_INVALID, RECEIPT_LATE, RECEIPT_FENCED } receipt;

/* No command of a term lower than the highest received; a higher one drops the buffered
   plans of lower terms (SimulatedAgent::admit_term). */
static bool sim_admit_term(sim_agent* a, uint32_t term) {
  if (term < a->term) return false;
  if (term > a->term) {
    a->term = term;
    int kept = 0;
    for (int i = 0; i < a->n_buffered; ++i)
      if (a->buffered[i].term >= term) a->buffered[kept++] = a->buffered[i];
    a->n_buffered = kept;
  }
  return true;
}

static bool plan_drives(const plan* p, uint64_t t) { return p->last >= p->anchor && t >= p->anchor && t <= p->last; }

static bool same_state(agent_state a, agent_state b) {
  return fabs(a.position.x - b.position.x) <= PLAN_STATE_TOLERANCE &&
         fabs(a.position.y - b.position.y) <= PLAN_STATE_TOLERANCE &&
         fabs(a.velocity.x - b.velocity.x) <= PLAN_STATE_TOLERANCE &&
         fabs(a.velocity.y - b.velocity.y) <= PLAN_STATE_TOLERANCE;
}

static bool sim_at_rest(const sim_agent* a) { return norm(a->state.velocity) <= 1e-9; }

static void sim_align(sim_agent* a, uint64_t state_tick, uint64_t k) {
  if (k == state_tick || state_tick > a->tick) return;
  const uint64_t shift = k - state_tick; /* wraps: every tick moves by the same amount */
  if (k < state_tick && state_tick - k > a->tick) return; /* would go below 0 */
  ++a->numbering;
  a->tick += shift;
  a->heard_at += shift;
  a->current.anchor += shift;
  a->current.last += shift;
  int kept = 0;
  for (int i = 0; i < a->n_buffered; ++i)
    if (a->buffered[i].p.anchor >= a->tick) a->buffered[kept++] = a->buffered[i];
  a->n_buffered = kept;
}

/* The first answer aligns; later a persistent offset beyond REALIGN_BEYOND ticks does, but
   only at rest with no plan left to drive (moving, a renumbering would move the robot in
   time; a smaller offset is how late its states come). */
static void sim_answered(sim_agent* a, uint64_t state_tick, uint64_t k) {
  const int64_t offset = (int64_t)(k - state_tick);
  if (!a->aligned) {
    a->aligned = true;
    sim_align(a, state_tick, k);
    return;
  }
  if (offset <= REALIGN_BEYOND && offset >= -REALIGN_BEYOND) {
    a->same_offset = 0;
    return;
  }
  a->same_offset = offset == a->offset ? a->same_offset + 1 : 1;
  a->offset = offset;
  if (a->same_offset >= REALIGN_AFTER && sim_at_rest(a) && !plan_drives(&a->current, a->tick)) {
    sim_align(a, state_tick, k);
    a->same_offset = 0;
  }
}

/* The coordinator tick a state answered by tick k belonged to (tick_of_state). */
static uint64_t tick_of_state(const sim_agent* a, uint64_t k, double state_wait) {
  if (!(state_wait > 0.0) || !(a->dt > 0.0)) return k;
  const double periods = floor(state_wait / a->dt);
  return periods >= (double)k ? 0 : k - (uint64_t)periods;
}

static receipt sim_receive(sim_agent* a, const plan_command* c, uint64_t state_tick, double state_wait) {
  const plan* p = &c->p;
  if (!finite2(p->u) || norm(p->u) > a->max_accel * (1.0 + 1e-6) || p->last < p->anchor ||
      !finite2(c->expected.position) || !finite2(c->expected.velocity))
    return RECEIPT_INVALID;
  if (!sim_admit_term(a, c->term)) return RECEIPT_FENCED;
  /* Align only by answers to states of the numbering we are in (SimulatedAgent::receive). */
  if (c->numbering == a->numbering) sim_answered(a, state_tick, tick_of_state(a, p->id, state_wait));
  if (p->id > a->heard_tick) a->heard_tick = p->id;
  a->heard_at = a->tick;
  /* Late, or computed in another numbering of our ticks: its anchor is another step now. */
  if (p->anchor < a->tick || c->numbering != a->numbering) return RECEIPT_LATE;
  if (a->n_buffered == MAX_BUFFERED) { /* drop the oldest */
    int oldest = 0;
    for (int i = 1; i < a->n_buffered; ++i)
      if (a->buffered[i].p.id < a->buffered[oldest].p.id) oldest = i;
    a->buffered[oldest] = a->buffered[--a->n_buffered];
  }
  a->buffered[a->n_buffered++] = *c;
  return RECEIPT_TAKEN;
}

/* plan_acceleration(): the plan's u on its steps, braking after, within the limits. */
static vec2 plan_acceleration(const plan* p, uint64_t t, vec2 v, double alpha, double v_max, double dt) {
  const vec2 wanted = plan_drives(p, t) ? p->u : braking_acceleration(v, alpha, dt);
  return within_limits(v, wanted, alpha, v_max, dt);
}

static void sim_step_with(sim_agent* a, vec2 u) {
  a->state = integrate(a->state, within_limits(a->state.velocity, u, a->max_accel, a->max_speed, a->dt), a->dt);
  ++a->tick;
}

static void sim_step_braking(sim_agent* a) {
  sim_step_with(a, braking_acceleration(a->state.velocity, a->max_accel, a->dt));
}

/* Real time: take the newest plan anchored here and computed for this very state, then
   one step under the current plan. Returns its lag, or NO_COMMAND_LAG when it brakes. */
static uint32_t sim_step(sim_agent* a) {
  const uint64_t t = a->tick;
  int best = -1;
  for (int i = 0; i < a->n_buffered; ++i)
    if (a->buffered[i].p.anchor == t && same_state(a->state, a->buffered[i].expected) &&
        (best < 0 || a->buffered[i].p.id > a->buffered[best].p.id))
      best = i;
  if (best >= 0) a->current = a->buffered[best].p;
  int kept = 0;
  for (int i = 0; i < a->n_buffered; ++i)
    if (a->buffered[i].p.anchor > t) a->buffered[kept++] = a->buffered[i];
  a->n_buffered = kept;
  const uint32_t lag = plan_drives(&a->current, t) ? (uint32_t)(t - a->current.anchor) : NO_COMMAND_LAG;
  a->state = integrate(a->state,
                       plan_acceleration(&a->current, t, a->state.velocity, a->max_accel, a->max_speed, a->dt),
                       a->dt);
  ++a->tick;
  return lag;
}

/* ---- realtime/sample_phase_lock.cpp ---- */
typedef struct {
  double dt, target, gain, max_shift;
  double sampled_at, next;
} sample_clock;

static double lock_next_sample(const sample_clock* c, double last_sample, double wait, bool own_tick) {
  if (!isfinite(wait) || !(c->dt > 0.0)) return last_sample + c->dt;
  double error = wait - c->target;
  if (!own_tick) { /* answered by another tick: the wait tells the phase only modulo a period */
    error = fmod(error, c->dt);
    if (error > 0.5 * c->dt) error -= c->dt;
    if (error < -0.5 * c->dt) error += c->dt;
  }
  double shift = c->gain * error;
  if (shift < -c->max_shift) shift = -c->max_shift;
  else if (c->max_shift < shift) shift = c->max_shift;
  return last_sample + c->dt + shift;
}

static void clock_start(sample_clock* c, double now) {
  c->sampled_at = now;
  c->next = now + c->dt;
}

static void clock_correct(sample_clock* c, double wait, bool own_tick) {
  c->next = lock_next_sample(c, c->sampled_at, wait, own_tick);
}

static int clock_take_due(sample_clock* c, double now) {
  if (now < c->next) return 0;
  const double late = (now - c->next) / c->dt;
  if (late >= MAX_CATCH_UP_STEPS) {
    clock_start(c, now);
    return MAX_CATCH_UP_STEPS;
  }
  const int steps = 1 + (int)late;
  for (int k = 0; k < steps; ++k) clock_start(c, c->next);
  return steps;
}

/* ---- options ---- */
typedef struct {
  const char* id;
  int domain;
  double start_x, start_y, radius, max_accel, max_speed, dt, watchdog;
  bool lockstep;
  const char* latency_out;
} options;

static void usage(FILE* f) {
  fprintf(f,
          "Simulated fleet agent (double integrator) over Cyclone DDS\n"
          "Usage: fleet_cyclone_agent --id ID [--start X Y] [--radius M] [--max-accel A] [--max-speed V]\n"
          "         [--dt S] [--domain 0-232] [--lockstep] [--watchdog S] [--capacity N] [--log-level L]\n"
          "         [--latency-out FILE]\n"
          "Without CYCLONEDDS_URI, the loopback-only configuration %s is used.\n",
          FLEET_CYCLONE_LOCAL_HOST_CONFIG);
}

static bool parse_double(const char* s, double* out) {
  char* end = NULL;
  errno = 0;
  const double v = strtod(s, &end);
  if (errno != 0 || end == s || *end != '\0' || !isfinite(v)) return false;
  *out = v;
  return true;
}

static bool parse_int(const char* s, long lo, long hi, long* out) {
  char* end = NULL;
  errno = 0;
  const long v = strtol(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) return false;
  *out = v;
  return true;
}

/* Returns 0 when parsed, 1 on a bad command line, -1 after --help. */
static int parse_args(int argc, char** argv, options* o) {
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const bool has1 = i + 1 < argc, has2 = i + 2 < argc;
    double* positive = NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage(stdout);
      return -1;
    } else if (strcmp(a, "--lockstep") == 0) {
      o->lockstep = true;
      continue;
    } else if (strcmp(a, "--id") == 0 && has1) {
      o->id = argv[++i];
      continue;
    } else if (strcmp(a, "--start") == 0 && has2) {
      if (!parse_double(argv[i + 1], &o->start_x) || !parse_double(argv[i + 2], &o->start_y)) {
        fprintf(stderr, "--start must be two finite numbers\n");
        return 1;
      }
      i += 2;
      continue;
    } else if (strcmp(a, "--domain") == 0 && has1) {
      long d;
      if (!parse_int(argv[++i], 0, 232, &d)) {
        fprintf(stderr, "--domain must be 0-232\n");
        return 1;
      }
      o->domain = (int)d;
      continue;
    } else if (strcmp(a, "--capacity") == 0 && has1) {
      long c; /* Cyclone's resource limits are unbounded by default: accepted for fleet_agent's command line */
      if (!parse_int(argv[++i], 1, 100000, &c)) {
        fprintf(stderr, "--capacity must be 1-100000\n");
        return 1;
      }
      continue;
    } else if (strcmp(a, "--log-level") == 0 && has1) {
      static const char* levels[] = {"trace", "debug", "info", "warn", "error"};
      const char* l = argv[++i];
      int found = -1;
      for (int k = 0; k < 5; ++k)
        if (strcmp(l, levels[k]) == 0) found = k;
      if (found < 0) {
        fprintf(stderr, "--log-level must be trace, debug, info, warn or error\n");
        return 1;
      }
      g_level = found;
      continue;
    } else if (strcmp(a, "--latency-out") == 0 && has1) {
      o->latency_out = argv[++i];
      continue;
    } else if ((strcmp(a, "--security") == 0 || strcmp(a, "--identity") == 0) && has1) {
      fprintf(stderr, "%s: DDS Security is not supported by fleet_cyclone_agent\n", a);
      return 1;
    } else if (strcmp(a, "--radius") == 0 && has1) {
      positive = &o->radius;
    } else if (strcmp(a, "--max-accel") == 0 && has1) {
      positive = &o->max_accel;
    } else if (strcmp(a, "--max-speed") == 0 && has1) {
      positive = &o->max_speed;
    } else if (strcmp(a, "--dt") == 0 && has1) {
      positive = &o->dt;
    } else if (strcmp(a, "--watchdog") == 0 && has1) {
      positive = &o->watchdog;
    } else {
      fprintf(stderr, "unknown or incomplete argument: %s\n", a);
      usage(stderr);
      return 1;
    }
    if (!parse_double(argv[++i], positive) || !(*positive > 0.0)) {
      fprintf(stderr, "%s must be a positive number\n", a);
      return 1;
    }
  }
  if (!o->id || !*o->id) {
    fprintf(stderr, "--id is required\n");
    return 1;
  }
  return 0;
}

/* ---- the agent ---- */
#define SENT_SLOTS 256 /* fleet_agent keeps the publish times of the newest 256 states */

typedef struct {
  double latency, state_wait;
} latency_sample;

typedef struct {
  options o;
  dds_entity_t participant, info_writer, state_writer, command_reader, world_reader;
  dds_entity_t waitset, command_ready;
  sim_agent sim;
  sample_clock clock;
  bool braking;
  double last_command, last_publish, last_invalid_note;
  uint64_t others_filtered; /* other agents' commands dropped by our own id filter */
  /* latency bookkeeping (--latency-out): tick -> publish time, a small ring */
  uint64_t sent_tick[SENT_SLOTS];
  double sent_at[SENT_SLOTS];
  bool sent_used[SENT_SLOTS];
  latency_sample* latencies;
  size_t n_latencies, cap_latencies;
} agent;

static fleet_msg_Time now_msg(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts); /* system_clock, as dds::now_msg */
  fleet_msg_Time t;
  t.sec = (int32_t)ts.tv_sec;
  t.nanosec = (uint32_t)ts.tv_nsec;
  return t;
}

static void publish_state(agent* a, uint32_t command_lag) {
  fleet_msg_AgentState m;
  memset(&m, 0, sizeof m);
  m.agent_id = (char*)a->o.id;
  m.position.x = a->sim.state.position.x;
  m.position.y = a->sim.state.position.y;
  m.velocity.x = a->sim.state.velocity.x;
  m.velocity.y = a->sim.state.velocity.y;
  m.stamp = now_msg();
  m.tick = a->sim.tick;
  m.command_lag = command_lag;
  m.plan_tick = a->sim.current.id;
  m.plan_anchor_tick = a->sim.current.anchor;
  m.plan_acceleration.x = a->sim.current.u.x;
  m.plan_acceleration.y = a->sim.current.u.y;
  m.plan_last_tick = a->sim.current.last;
  m.heard_tick = a->sim.heard_tick;
  m.heard_at_tick = a->sim.heard_at;
  m.numbering = a->sim.numbering;
  m.term = a->sim.term;
  const dds_return_t rc = dds_write(a->state_writer, &m);
  if (rc != DDS_RETCODE_OK) log_at(3, "fleet/agent_state: write failed (%s)", dds_strretcode(rc));
  if (a->o.latency_out) {
    const size_t slot = (size_t)(a->sim.tick % SENT_SLOTS);
    a->sent_tick[slot] = a->sim.tick;
    a->sent_at[slot] = wall_clock();
    a->sent_used[slot] = true;
  }
}

static void record_latency(agent* a, uint64_t state_tick, double state_wait) {
  const size_t slot = (size_t)(state_tick % SENT_SLOTS);
  if (!a->o.latency_out || !a->sent_used[slot] || a->sent_tick[slot] != state_tick) return;
  a->sent_used[slot] = false; /* count each state once */
  if (a->n_latencies == a->cap_latencies) {
    const size_t cap = a->cap_latencies ? 2 * a->cap_latencies : 1024;
    latency_sample* p = realloc(a->latencies, cap * sizeof *p);
    if (!p) return;
    a->latencies = p;
    a->cap_latencies = cap;
  }
  a->latencies[a->n_latencies].latency = wall_clock() - a->sent_at[slot];
  a->latencies[a->n_latencies].state_wait = state_wait;
  ++a->n_latencies;
}

/* One command of our own id (agent_node.cpp, take_commands). */
static void handle_command(agent* a, const fleet_msg_AgentCommand* cmd, double now) {
  const vec2 u = v2(cmd->acceleration.x, cmd->acceleration.y);
  if (a->o.lockstep) {
    /* The command of this very step; a restarted coordinator may be ahead of us. */
    if (!sim_admit_term(&a->sim, cmd->term)) return;
    if (!finite2(u) || norm(u) > a->o.max_accel * (1.0 + 1e-6) || cmd->tick < a->sim.tick) {
      if (cmd->tick >= a->sim.tick)
        log_at(3, "agent '%s': command of tick %" PRIu64 " ignored (non-finite or beyond alpha)", a->o.id, cmd->tick);
      return;
    }
    a->sim.tick = cmd->tick;
    sim_step_with(&a->sim, u);
    publish_state(a, 0);
    a->last_publish = now;
  } else {
    plan_command c;
    c.p.id = cmd->tick;
    c.p.anchor = cmd->anchor_tick;
    c.p.last = cmd->valid_through_tick;
    c.p.u = u;
    c.expected.position = v2(cmd->expected_position.x, cmd->expected_position.y);
    c.expected.velocity = v2(cmd->expected_velocity.x, cmd->expected_velocity.y);
    c.numbering = cmd->numbering;
    c.term = cmd->term;
    const uint64_t newest = a->sim.tick; /* the state published last */
    const receipt r = sim_receive(&a->sim, &c, cmd->state_tick, cmd->state_wait);
    if (r == RECEIPT_FENCED) return; /* a replaced daemon's: not a command at all */
    if (r == RECEIPT_INVALID) {
      if (now - a->last_invalid_note > 1.0) {
        log_at(3,
               "agent '%s': command of tick %" PRIu64 " (anchor %" PRIu64 ", through %" PRIu64
               ") ignored: non-finite, beyond alpha or its last step before its anchor",
               a->o.id, cmd->tick, cmd->anchor_tick, cmd->valid_through_tick);
        a->last_invalid_note = now;
      }
      return;
    }
    /* The wait of the state just sent tells where the coordinator's tick is: move the
       next sample now, before it is due. */
    if (cmd->state_tick == newest) clock_correct(&a->clock, cmd->state_wait, cmd->tick == cmd->state_tick);
  }
  if (a->braking) log_at(2, "agent '%s': commands are back", a->o.id);
  a->braking = false;
  a->last_command = now;
  record_latency(a, cmd->state_tick, cmd->state_wait);
}

static void take_commands(agent* a, double now) {
  enum { BATCH = 64 };
  void* samples[BATCH];
  dds_sample_info_t infos[BATCH];
  for (;;) {
    for (int i = 0; i < BATCH; ++i) samples[i] = NULL;
    const dds_return_t n = dds_take(a->command_reader, samples, infos, BATCH, BATCH);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue; /* disposal / unregistration notices */
      const fleet_msg_AgentCommand* cmd = samples[i];
      /* No content filter reaches a non-Fast-DDS reader: every agent's commands arrive. */
      if (!cmd->agent_id || strcmp(cmd->agent_id, a->o.id) != 0) {
        ++a->others_filtered;
        continue;
      }
      handle_command(a, cmd, now);
    }
    dds_return_loan(a->command_reader, samples, n);
    if (n < BATCH) break;
  }
}

static int subscription_matched(dds_entity_t reader) {
  dds_subscription_matched_status_t s;
  if (dds_get_subscription_matched_status(reader, &s) != DDS_RETCODE_OK) return 0;
  return (int)s.current_count;
}

/* Matched writers not known to have lost their liveliness (alive, or not yet
   asserted), as FleetReader::writers_not_known_dead counts them. */
static int writers_not_known_dead(dds_entity_t reader) {
  dds_liveliness_changed_status_t s;
  if (dds_get_liveliness_changed_status(reader, &s) != DDS_RETCODE_OK) return 0;
  const int pending = subscription_matched(reader) - (int)s.not_alive_count;
  return (int)s.alive_count > pending ? (int)s.alive_count : pending;
}

static void wait_commands(agent* a, double timeout_s) {
  if (timeout_s < 0.0) timeout_s = 0.0;
  (void)dds_waitset_wait(a->waitset, NULL, 0, (dds_duration_t)(timeout_s * 1e9));
}

static dds_qos_t* fleet_qos(bool transient_local, int32_t depth) {
  /* Every writer and reader: RELIABLE (100 ms blocking, Fast DDS's default), KEEP_LAST
     per instance; transient-local for World, AgentInfo, GoalRequest, AgentStatus,
     Diagnostics and the AgentState writer. topics.cpp, apply(). */
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability(q, transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  /* Plain CDR (XCDR1), Fast DDS 2.9's encoding of these final types. */
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, xcdr1);
  return q;
}

static int create_entities(agent* a) {
  a->participant = dds_create_participant((dds_domainid_t)a->o.domain, NULL, NULL);
  if (a->participant < 0) {
    log_at(4, "cannot create a DDS participant on domain %d: %s", a->o.domain, dds_strretcode(a->participant));
    return 2;
  }
  const dds_entity_t t_world = dds_create_topic(a->participant, &fleet_msg_World_desc, "fleet/world", NULL, NULL);
  const dds_entity_t t_info =
      dds_create_topic(a->participant, &fleet_msg_AgentInfo_desc, "fleet/agent_info", NULL, NULL);
  const dds_entity_t t_state =
      dds_create_topic(a->participant, &fleet_msg_AgentState_desc, "fleet/agent_state", NULL, NULL);
  const dds_entity_t t_command =
      dds_create_topic(a->participant, &fleet_msg_AgentCommand_desc, "fleet/agent_command", NULL, NULL);
  if (t_world < 0 || t_info < 0 || t_state < 0 || t_command < 0) {
    log_at(4, "cannot create the fleet's topics");
    return 2;
  }

  dds_qos_t* q = fleet_qos(true, 1);
  a->info_writer = dds_create_writer(a->participant, t_info, q, NULL);
  dds_delete_qos(q);

  /* States: KEEP_LAST 400 per instance, transient-local, so that a recorder that falls
     behind or joins late still gets every tick. Cyclone keeps for late joiners what the
     durability-service history says (default: 1): more than 400 here, because a Fast DDS
     reader can reach a Cyclone writer up to about a second late (the first SEDP
     heartbeat of a Fast DDS participant can arrive before Cyclone knows it, and the next
     comes a heartbeat period later), and a lockstep fleet runs over 1000 ticks in that
     second. What a writer retains is not on the wire (docs/interop.md). */
  q = fleet_qos(true, STATE_HISTORY);
  dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, STATE_LATE_JOINER_HISTORY, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  a->state_writer = dds_create_writer(a->participant, t_state, q, NULL);
  dds_delete_qos(q);

  /* Commands: volatile, KEEP_LAST 1; reliable in lockstep, newest-wins (best effort) in
     real time (FLEET_STREAM_DELIVERY=reliable keeps it reliable, as fleet_agent). */
  const char* forced = getenv("FLEET_STREAM_DELIVERY");
  const bool newest_wins = !a->o.lockstep && !(forced && strcmp(forced, "reliable") == 0);
  q = fleet_qos(false, 1);
  if (newest_wins) dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  /* Owned: only the strongest live daemon's commands (a standby's are dropped). */
  dds_qset_ownership(q, DDS_OWNERSHIP_EXCLUSIVE);
  a->command_reader = dds_create_reader(a->participant, t_command, q, NULL);
  dds_delete_qos(q);

  /* World: read only for the daemon's liveliness (automatic, 2 s lease). */
  q = fleet_qos(true, 1);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_SECS(DAEMON_LIVELINESS_LEASE_S));
  a->world_reader = dds_create_reader(a->participant, t_world, q, NULL);
  dds_delete_qos(q);

  if (a->info_writer < 0 || a->state_writer < 0 || a->command_reader < 0 || a->world_reader < 0) {
    log_at(4, "cannot create the fleet's readers and writers");
    return 2;
  }
  a->waitset = dds_create_waitset(a->participant);
  a->command_ready = dds_create_readcondition(a->command_reader, DDS_NOT_READ_SAMPLE_STATE);
  if (a->waitset < 0 || a->command_ready < 0 || dds_waitset_attach(a->waitset, a->command_ready, 0) < 0) {
    log_at(4, "cannot create the command waitset");
    return 2;
  }

  fleet_msg_AgentInfo info;
  info.agent_id = (char*)a->o.id;
  info.radius = a->o.radius;
  info.max_accel = a->o.max_accel;
  info.max_speed = a->o.max_speed;
  const dds_return_t rc = dds_write(a->info_writer, &info);
  if (rc != DDS_RETCODE_OK) log_at(3, "fleet/agent_info: write failed (%s)", dds_strretcode(rc));
  return 0;
}

static void write_latency_log(const agent* a) {
  FILE* f = fopen(a->o.latency_out, "w");
  if (!f) {
    log_at(4, "agent '%s': cannot write %s", a->o.id, a->o.latency_out);
    return;
  }
  for (size_t i = 0; i < a->n_latencies; ++i)
    fprintf(f, "%.9g %.9g\n", a->latencies[i].latency, a->latencies[i].state_wait);
  if (fclose(f) != 0) log_at(4, "agent '%s': cannot write %s", a->o.id, a->o.latency_out);
}

/* agent_node.cpp, AgentNode::run. */
static int run(agent* a) {
  /* Speak only once a coordinator can answer: a state the daemon sees before our
     command reader has matched would get its command lost (commands are volatile). */
  const double t0 = wall_clock();
  while (!g_stop && subscription_matched(a->command_reader) == 0 && wall_clock() - t0 < MATCH_TIMEOUT_S) {
    const struct timespec pause = {0, 5000000};
    nanosleep(&pause, NULL);
  }
  log_at(2, "agent '%s': command reader matched %d writer(s) after %.2f s", a->o.id,
         subscription_matched(a->command_reader), wall_clock() - t0);
  publish_state(a, NO_COMMAND_LAG);
  a->last_command = a->last_publish = wall_clock();
  clock_start(&a->clock, a->last_command);
  double last_slow_note = 0.0;
  while (!g_stop) {
    double deadline = wall_clock() + 0.1; /* and look at the stop flag now and then */
    deadline = min_d(deadline, (!a->o.lockstep || a->braking) ? a->clock.next : a->last_publish + REPUBLISH_S);
    if (!a->braking) deadline = min_d(deadline, a->last_command + a->o.watchdog);
    wait_commands(a, deadline - wall_clock());
    const double now = wall_clock();
    take_commands(a, now);
    if (!a->braking && now - a->last_command > a->o.watchdog) {
      /* Real time: the plan it follows brakes it (braking earlier would leave the future
         the daemon checked the others against). Lockstep: brake only when the daemon is
         gone (its World writer's liveliness), not when it is merely slow. */
      if (!a->o.lockstep) {
        log_at(3, "agent '%s': no command for %.2f s; its plan brakes it to rest", a->o.id, now - a->last_command);
        a->braking = true;
      } else if (writers_not_known_dead(a->world_reader) == 0) {
        log_at(3, "agent '%s': no command for %.2f s and the daemon is gone, braking to rest", a->o.id,
               now - a->last_command);
        a->braking = true;
      } else if (now - last_slow_note > 5.0) {
        log_at(2, "agent '%s': no command for %.2f s; the daemon is alive, waiting", a->o.id, now - a->last_command);
        last_slow_note = now;
      }
    }
    if (a->o.lockstep && !a->braking) {
      if (now - a->last_publish > REPUBLISH_S) { /* the coordinator may not have heard us */
        publish_state(a, 0);
        a->last_publish = now;
      }
      clock_start(&a->clock, now);
      continue;
    }
    /* Every step that fell due, each with the held command if it may drive that step,
       else braking. */
    const int due = clock_take_due(&a->clock, now);
    if (due == 0) continue;
    for (int k = 0; k < due; ++k) {
      uint32_t lag = NO_COMMAND_LAG;
      if (a->braking && a->o.lockstep) sim_step_braking(&a->sim);
      else lag = sim_step(&a->sim);
      publish_state(a, lag);
    }
    a->last_publish = now;
  }
  log_at(1, "agent '%s': %" PRIu64 " commands of other agents dropped by the id filter", a->o.id, a->others_filtered);
  if (a->o.latency_out) write_latency_log(a);
  return 0;
}

int main(int argc, char** argv) {
  options o = {.id = NULL,
               .domain = 0,
               .start_x = 0.0,
               .start_y = 0.0,
               .radius = 0.2,
               .max_accel = 1.0,
               .max_speed = 0.5,
               .dt = 0.05,
               .watchdog = 0.5,
               .lockstep = false,
               .latency_out = NULL};
  const int parsed = parse_args(argc, argv, &o);
  if (parsed != 0) return parsed < 0 ? 0 : 1;
  g_id = o.id;
  /* Loopback only unless the user chose a configuration. */
  if (!getenv("CYCLONEDDS_URI")) setenv("CYCLONEDDS_URI", "file://" FLEET_CYCLONE_LOCAL_HOST_CONFIG, 0);
  log_at(2, "Cyclone DDS configuration: %s", getenv("CYCLONEDDS_URI"));

  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);

  static agent a; /* zeroed */
  a.o = o;
  a.sim.state.position = v2(o.start_x, o.start_y);
  a.sim.max_accel = o.max_accel;
  a.sim.max_speed = o.max_speed;
  a.sim.dt = o.dt;
  a.sim.current.anchor = 1; /* no plan yet */
  a.clock.dt = o.dt;
  a.clock.target = TARGET_STATE_WAIT;
  a.clock.gain = 0.5;
  a.clock.max_shift = 0.25 * o.dt;
  a.last_invalid_note = -1e9;
  int rc = create_entities(&a);
  if (rc == 0) rc = run(&a);
  if (a.participant > 0) dds_delete(a.participant);
  free(a.latencies);
  return rc;
}
