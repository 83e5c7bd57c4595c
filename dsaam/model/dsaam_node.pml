/* SPDX-License-Identifier: MIT
 *
 * DSAAM node semantics (thesis ch. 2, sect. 2.4.2.2), extended with observation flows
 * (sect. 2.6.2), with bounded input buffers and a stop time.
 *
 * This file is topology independent. gen_model.py prepends a generated header that
 * defines the topology tables below as preprocessor macros (so that they cost no state
 * and every statement that reads them stays local for the partial order reduction), and
 * appends the init process. One instance of `node` runs per DSAAM node.
 *
 * Topology interface (all indices are global; outputs and inputs are numbered node by
 * node, so node n owns outputs OUT_LO(n) .. OUT_HI(n)-1 and inputs IN_LO(n) .. IN_HI(n)-1):
 *   NNODES, NOUT, NIN, MAXOUT, MAXIN   counts (MAX* = largest per-node count, >= 1)
 *   QCAP, STOP                         largest buffer capacity, stop time
 *   IN_CAP(j)       capacity Q_j of the buffer of input j (<= QCAP)
 *   OUT_LO(n) OUT_HI(n) IN_LO(n) IN_HI(n)
 *   OUT_OBS(k)      1 if output k is an observation flow, 0 if prediction
 *   OUT_START(k)    timestamp of the first message of output k
 *   OUT_NP(k)       number of periods in the (cyclic) period list of output k
 *   OUT_DELTA(k,p)  p-th period of output k
 *   OUT_SINKS(k)    bitmask over global inputs: F(OF_k), the sinks of output k
 *   IN_SRC(j)       the output that feeds input j
 *   IN_NODE(j)      the node that owns input j
 *   NODE_NAME(n) OUT_NAME(k)  mtype constants naming nodes and flows (for printf only)
 *   SERVE_OPTIONS   one `SERVE(j)` per global input j
 *
 * Optional preprocessor switches (spin -D...):
 *   POLLING             busy-waiting node: Co on an empty buffer returns to Wa (and selects
 *                       the same input again), Em with no room at any unserved sink loops;
 *                       deadlocks then show up as non-progress cycles (pan -l -f) instead
 *                       of invalid end states.
 *   MUTANT_LOOKAHEAD=d  deliberately broken node: an output at S competes as if it were at
 *                       S-d, i.e. it may be emitted before inputs < S are consumed (the
 *                       invalid sequence of fig. 2.8). Used to show the rule asserts bite.
 *   NO_BE_ASSERT        drop the emission-time restatement of the be guard, so that such a
 *                       mutant is caught by the rule 2 check on the later consumption.
 */

#define EV_NONE 0
#define EV_OUT  1
#define EV_IN   2

/* Event keys: (time, class), class 0 = pred output, 1 = input, 2 = obs output.
 * Folded into one integer time*3+class; equal keys are broken by index order. */
#define KEY(t, cls) ((t) * 3 + (cls))
#ifdef MUTANT_LOOKAHEAD
#define OUT_KEY(s, obs) (KEY(s, ((obs) -> 2 : 0)) - 3 * (MUTANT_LOOKAHEAD))
#else
#define OUT_KEY(s, obs) KEY(s, ((obs) -> 2 : 0))
#endif
#define NOKEY 32767

/* B_j: FIFO buffer of input j, holds up(t) = t+delta. Promela channel arrays share one
 * capacity, so it is QCAP and full(B_j) is len(B_j) >= IN_CAP(j). */
chan B[NIN] = [QCAP] of { byte };

byte fin_S[NOUT];                   /* S_k of every output when its node ended */
byte fin_T[NIN];                    /* T_j of every input when its node ended */
byte ndone;                         /* number of nodes that ended */

/* snd_j / recv_j pair, taken together (rendezvous of sect. 2.4.1.3): guard IF_j in alpha
 * (the emitting node still has to serve j) and not full(B_j); op enqueue(B_j, Msg),
 * alpha := alpha \ {IF_j}. One option per global input; alpha is only ever non-empty on
 * the inputs of the output currently emitted, so the other options are disabled. */
#define SERVE(j)                                                                         \
  :: atomic { (alpha & (1 << (j))) != 0 && len(B[j]) < IN_CAP(j) ->                       \
       B[j]!msg;                                                                         \
       alpha = alpha & ~(1 << (j));                                                      \
       printf("MSC: %e emits %e t=%d to %e\n", NODE_NAME(n), OUT_NAME(gk), S[m],          \
              NODE_NAME(IN_NODE(j))) };                                                  \
  progress_snd_##j:                                                                      \
     skip

proctype node(byte n)
{
  byte S[MAXOUT];   /* S_k  (local output index) */
  byte P[MAXOUT];   /* index into the period list of output k */
  byte T[MAXIN];    /* T_j  (local input index) */
  int alpha;        /* alpha^n: inputs not yet served by the current emission (bitmask) */
  byte m;           /* selected output/input (local index) */
  byte gk;          /* global index of the selected output / input */
  byte kind;        /* EV_OUT (be), EV_IN (bc), EV_NONE (all events ended) */
  byte msg;         /* Msg := up(S_m) */
  byte nxt;         /* first(B_m) */
  byte d;
  short lastc = -1; /* timestamp of the last consumed message (rule 1) */
  short lastp = -1; /* largest emitted pred timestamp (rule 2) */
  short lasto = -1; /* largest emitted obs timestamp (rule 2) */
  short key, best;
  byte i;
  /* Constant true flags, conjoined into the assertions only so that a violation names
   * the rule it breaks (pan prints the text of the failed assertion). */
  bool rule1 = 1, rule2 = 1, rule3 = 1, rule4 = 1, guard_be = 1, flow = 1;

  d_step {
    i = 0;
    do
    :: i < OUT_HI(n) - OUT_LO(n) -> S[i] = OUT_START(OUT_LO(n) + i); P[i] = 0; i++
    :: else -> break
    od;
    i = 0;
    do   /* time-consistent start: T_j = S of the source of j */
    :: i < IN_HI(n) - IN_LO(n) -> T[i] = OUT_START(IN_SRC(IN_LO(n) + i)); i++
    :: else -> break
    od;
    i = 0
  };

Wa:
  /* Wait: select the non-ended event with the smallest key. Choosing an output is edge
   * be (guard: min key is an output), choosing an input is edge bc. Ended events
   * (timestamp >= STOP) are never selected. Only node-local data is read.
   * (The one-option `if` only carries the label: Spin refuses a goto onto a d_step.) */
  if
  :: d_step {
    kind = EV_NONE; best = NOKEY; m = 0;
    i = 0;
    do
    :: i < OUT_HI(n) - OUT_LO(n) ->
       if
       :: S[i] < STOP ->
          key = OUT_KEY(S[i], OUT_OBS(OUT_LO(n) + i));
          if
          :: key < best -> best = key; kind = EV_OUT; m = i
          :: else -> skip
          fi
       :: else -> skip
       fi;
       i++
    :: else -> break
    od;
    i = 0;
    do
    :: i < IN_HI(n) - IN_LO(n) ->
       if
       :: T[i] < STOP && KEY(T[i], 1) < best -> best = KEY(T[i], 1); kind = EV_IN; m = i
       :: else -> skip
       fi;
       i++
    :: else -> break
    od;
    i = 0; key = 0; best = 0
  }
  fi;
  if
  :: kind == EV_OUT -> goto Em
  :: kind == EV_IN -> goto Co
  :: kind == EV_NONE -> goto Done
  fi;

Em:
  /* be (continued): alpha := F(OF_m), Msg := up(S_m). Rules checked on emission:
   * rule 3 - a pred message at S needs every consumed timestamp < S, an obs message
   * every consumed timestamp <= S; the be guard itself - no non-ended input may still
   * hold a message the emission has to wait for (pred: T_j >= S, obs: T_j > S). */
  gk = OUT_LO(n) + m;
  d_step {
    d = OUT_DELTA(gk, P[m]);
    assert(flow && d > 0);
    msg = S[m] + d;
    alpha = OUT_SINKS(gk);
    if
    :: OUT_OBS(gk) -> assert(rule3 && S[m] >= lastc)
    :: else -> assert(rule3 && S[m] > lastc)
    fi;
    i = 0;
    do
    :: i < IN_HI(n) - IN_LO(n) ->
#ifndef NO_BE_ASSERT
       assert(guard_be && (T[i] >= STOP || (OUT_OBS(gk) && T[i] > S[m]) ||
                           (!OUT_OBS(gk) && T[i] >= S[m])));
#endif
       i++
    :: else -> break
    od;
    i = 0; d = 0
  };
  do
  SERVE_OPTIONS
  :: d_step {  /* ee: guard alpha = {}; op S_m := up(S_m) */
       alpha == 0 ->
       if
       :: OUT_OBS(gk) -> lasto = S[m]
       :: else -> lastp = S[m]
       fi;
       S[m] = msg;
       P[m] = (P[m] + 1) % OUT_NP(gk);
       msg = 0
     };
     goto Wa
#ifdef POLLING
  :: alpha != 0 && POLL_BLOCKED -> skip   /* no unserved sink has room: busy-wait */
#endif
  od;

Co:
  /* ec: guard not empty(B_m); op T_m := first(B_m), dequeue(B_m). The consumed message
   * has timestamp T_m (before the update). Rules checked on consumption:
   * rule 1 - consumed timestamps never decrease, whatever the input;
   * rule 2 - not below any emitted pred timestamp, strictly above any emitted obs one;
   * flow  - the carried next timestamp is T_m + delta (constant period flows). */
  gk = IN_LO(n) + m;
#ifdef POLLING
  if
  :: len(B[gk]) == 0 -> goto Wa
  :: else -> skip
  fi;
#endif
  atomic {
    B[gk]?nxt;
    assert(T[m] < STOP);
    assert(rule1 && T[m] >= lastc);
    assert(rule2 && T[m] >= lastp && T[m] > lasto);
    assert(flow && nxt > T[m]);
    assert(flow && (OUT_NP(IN_SRC(gk)) > 1 || nxt == T[m] + OUT_DELTA(IN_SRC(gk), 0)));
    printf("MSC: %e consumes %e t=%d (next %d)\n", NODE_NAME(n), OUT_NAME(IN_SRC(gk)), T[m], nxt);
    lastc = T[m];
    T[m] = nxt;
    nxt = 0
  };
progress_rcv:   /* a visible progress state (labels inside atomic are invisible) */
  skip;
  goto Wa;

Done:
  /* Every event ended. Rule 4 (nothing lost): every message enqueued for this node was
   * consumed, since a source never emits at S >= STOP. The last node to end checks the
   * whole system: all buffers empty and every T_j equal to the final S of its source. */
  i = 0;
  d_step {
    do
    :: i < IN_HI(n) - IN_LO(n) ->
       assert(rule4 && len(B[IN_LO(n) + i]) == 0);
       fin_T[IN_LO(n) + i] = T[i];
       i++
    :: else -> break
    od;
    i = 0;
    do
    :: i < OUT_HI(n) - OUT_LO(n) -> fin_S[OUT_LO(n) + i] = S[i]; i++
    :: else -> break
    od;
    ndone++;
    if
    :: ndone == NNODES ->
       i = 0;
       do
       :: i < NIN -> assert(rule4 && len(B[i]) == 0 && fin_T[i] == fin_S[IN_SRC(i)]); i++
       :: else -> break
       od
    :: else -> skip
    fi;
    i = 0
  }
}
