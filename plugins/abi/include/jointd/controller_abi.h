/*
 * jointd controller plugin ABI — the one seam between the daemon and a controller.
 *
 * A controller plugin is a shared object that exports one C function, `jointd_controller_entry`,
 * returning a static descriptor. The loader refuses a descriptor whose `abi_version` is not
 * JOINTD_CONTROLLER_ABI_VERSION. One instance controls one joint.
 *
 * Lifecycle: create -> configure -> activate -> update... -> deactivate -> destroy.
 * create, configure, activate, deactivate and destroy run off the real-time path and may allocate.
 * Functions marked [RT] run on a real-time thread: they must not allocate, lock, block, do I/O or
 * throw. Parameters are plain doubles in declaration order (ints, bools and enum indices too), so
 * validation, runtime tweaking and documentation are generic.
 */
#ifndef JOINTD_CONTROLLER_ABI_H
#define JOINTD_CONTROLLER_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define JOINTD_CONTROLLER_ABI_VERSION 2u
#define JOINTD_CONTROLLER_ENTRY_SYMBOL "jointd_controller_entry"
#define JOINTD_MAX_PARAMS 32u

typedef enum jointd_param_type {
  JOINTD_PARAM_DOUBLE = 0,
  JOINTD_PARAM_INT = 1,
  JOINTD_PARAM_BOOL = 2,
  JOINTD_PARAM_ENUM = 3 /* value is an index into `choices` */
} jointd_param_type;

/* A parameter that may change while the controller is active; others are fixed at configure. */
#define JOINTD_PARAM_RUNTIME 1u
/* An upper bound (an output clamp, a largest correction): at runtime it may be lowered, but never
 * raised above the value the daemon's configuration gave it. */
#define JOINTD_PARAM_LIMIT 2u
/* The controller may measure the value itself: besides its range, the parameter takes
 * JOINTD_PARAM_AUTO_VALUE, written `auto` in a config or on the control socket. */
#define JOINTD_PARAM_AUTO 4u
#define JOINTD_PARAM_AUTO_VALUE (-1.0)

typedef struct jointd_param_decl {
  const char* name;
  jointd_param_type type;
  const char* unit; /* "" when dimensionless */
  double min_value; /* inclusive range; for enums 0 .. count-1 */
  double max_value;
  double default_value;
  const char* doc;            /* one line */
  const char* const* choices; /* NULL-terminated names, JOINTD_PARAM_ENUM only */
  uint32_t flags;             /* JOINTD_PARAM_RUNTIME, JOINTD_PARAM_LIMIT, JOINTD_PARAM_AUTO */
} jointd_param_decl;

/* Which task runs the controller: the 50 Hz trajectory task or the 250 Hz joint loop. */
typedef enum jointd_rate { JOINTD_RATE_TRAJECTORY = 0, JOINTD_RATE_JOINT = 1 } jointd_rate;

/* Set by the daemon in jointd_joint_signals.flags. */
#define JOINTD_SIGNAL_LEARNING_FROZEN 1u /* keep the output, do not learn (supervisor, fault) */
#define JOINTD_SIGNAL_MOTION_ACTIVE 2u   /* a cyclic motion is running and `phase` is valid */
/* Bits 8-11: the supervisor's slow-down n (0-15) of a learner that began to diverge. It learns at
 * 2^-n of its own rate (its alpha, its learning gain); 0, the rate it was configured with. A
 * plugin that ignores the bits is not slowed, only rolled back and frozen. */
#define JOINTD_SIGNAL_SLOWDOWN_SHIFT 8u
#define JOINTD_SIGNAL_SLOWDOWN_MASK (15u << JOINTD_SIGNAL_SLOWDOWN_SHIFT)

/* One joint's signals for one tick. A stack of controllers shares it: each reads what earlier
 * stages wrote. Angles in rad, velocities in rad/s, currents in A, motor command in V. */
typedef struct jointd_joint_signals {
  /* State, written by the daemon before the stack runs. */
  double phase;           /* of the cyclic motion, [0, 1) */
  double motion_period_s; /* period of the cyclic motion, 0 when none */
  uint64_t motion_cycle;  /* index of the current motion cycle */
  double position_desired;
  double velocity_desired;
  double position_measured;
  double velocity_measured;
  double motor_current;
  uint32_t flags; /* JOINTD_SIGNAL_* */
  /* Stack outputs. */
  double position_correction; /* learning feed-forward added to the desired position */
  double velocity_setpoint;   /* input of joint-rate (velocity loop) controllers */
  double motor_command;       /* output of the velocity loop */
} jointd_joint_signals;

typedef struct jointd_create_info {
  const char* joint_name;
  double period_s; /* period of the task the controller runs in */
} jointd_create_info;

/* A delay a learner measured on line (its `auto` parameters): in ticks of its task. */
typedef struct jointd_delay_estimate {
  uint32_t delay_ticks;
  double confidence; /* -1..1: the normalised correlation at that delay */
  uint32_t samples;  /* ticks the estimate was made from */
  uint32_t count;    /* estimates made since configure; a new one is a new count */
  uint64_t cycle;    /* the motion cycle whose first tick closed its window */
} jointd_delay_estimate;

/* Optional operations of a learning controller (FAM, ILC). All [RT] except state_size. */
typedef struct jointd_learner_ops {
  /* Size in bytes of the exported state; fixed after configure. */
  size_t (*state_size)(const void* self);
  /* [RT] Copy the learned state into buf (state_size bytes, self-describing). 0 on success.
   * A bounded copy: the daemon checksums the blob off the RT thread (learned_state.hpp). */
  int (*export_state)(const void* self, void* buf, size_t len);
  /* [RT] Replace the learned state; rejects a blob of another controller, joint or shape with a
   * reason. A bounded copy: the daemon has verified the blob's checksum and cells beforehand. */
  int (*import_state)(void* self, const void* buf, size_t len, char* err, size_t err_len);
  void (*reset)(void* self);      /* [RT] forget everything learned */
  void (*checkpoint)(void* self); /* [RT] remember the current state as the one to roll back to */
  void (*rollback)(void* self);   /* [RT] return to the last checkpoint */
  /* [RT] Optional (may be NULL): the delay it measured, 0 when it has one, -1 when it has none
   * (no `auto` parameter, or not measured yet). */
  int (*delay_estimate)(const void* self, jointd_delay_estimate* out);
} jointd_learner_ops;

typedef struct jointd_controller_descriptor {
  uint32_t abi_version; /* JOINTD_CONTROLLER_ABI_VERSION */
  const char* name;     /* e.g. "fam" */
  const char* summary;  /* one line */
  jointd_rate rate;
  size_t param_count; /* <= JOINTD_MAX_PARAMS */
  const jointd_param_decl* params;

  void* (*create)(const jointd_create_info* info); /* NULL on failure */
  void (*destroy)(void* self);
  /* Validate and apply every parameter; may allocate. 0 on success, else a message in err. */
  int (*configure)(void* self, const double* params, char* err, size_t err_len);
  void (*activate)(void* self);   /* reset transient state (integrators, queues) */
  void (*deactivate)(void* self); /* stop driving; keep learned state */
  /* [RT] Apply runtime parameters, already range-checked by the daemon. */
  void (*set_params)(void* self, const double* params);
  /* [RT] One tick: read `io`, write this controller's outputs into it. */
  void (*update)(void* self, jointd_joint_signals* io);

  const jointd_learner_ops* learner; /* NULL for controllers that do not learn */
} jointd_controller_descriptor;

typedef const jointd_controller_descriptor* (*jointd_controller_entry_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* JOINTD_CONTROLLER_ABI_H */
