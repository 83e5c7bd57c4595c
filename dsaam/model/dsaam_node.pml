/* SPDX-License-Identifier: MIT
 *
 * DSAAM node semantics (thesis ch. 2, sect. 2.4.2.2), extended with observation and event
 * flows (sect. 2.6.2), with bounded input buffers and a stop time.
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
 *   EVENTS          defined when the topology has event flows; then also
 *   OUT_EV(k) IN_EV(j)  1 if output k / the source of input j is an event flow
 *   REQ_CHANGED(n)  true when a sink of an event output of node n made a request the node
 *                   has not looked at (fresh[j]; a flag, not a comparison of values, so
 *                   that a request changed and changed back is not missed)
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
 *   MUTANT_GRANT=d      deliberately broken source: it grants d beyond its time (the
 *                       timestamp of its next event), so that it may still emit below a
 *                       grant: the sink's `grant` assertion must catch it.
 *
 * Event flows (node.hpp, "Event flows"). An event output is no event of its node: after
 * every callback (a consumption, or the emission of a pred/obs output) at t, the node may
 * or may not emit on each of its event outputs at t (Ev: both choices are explored). An
 * event input's key is (t, 1) of its front message, or (H, 1) with H its horizon when its
 * buffer is empty. Its grants are the shared gr[k] ("no message before gr[k]" beyond those
 * enqueued: a grant is written only once every earlier message of the flow is in its
 * buffers), read by the sink when its buffer is empty; the implementation sends them in
 * band, in order, and drains them at once, which gives the sink the same horizons. A sink
 * whose smallest key is such a horizon asks its source (Rq: req[j]) for the timestamp it
 * needs, or for what its own event sinks ask of it if less; a source grants its next
 * event's timestamp when that reaches a request, from Wa, and also while blocked in Co or
 * Em; STOP when it ends. Simplification: a node blocked serving an event message (Ev)
 * answers no request meanwhile (the implementation does).
 */

#define EV_NONE 0
#define EV_OUT  1
#define EV_IN   2
#define EV_RQ   3   /* an event input with an empty buffer: its horizon holds the node back */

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

#ifdef EVENTS
#define NOREQ 255
byte req[NIN];    /* event inputs: the sink's latest request (NOREQ: none) */
bool fresh[NIN];  /* set with each new request, cleared when its source looks at it */
byte gr[NOUT];    /* event outputs: the source's latest grant */
#ifndef MUTANT_GRANT
#define MUTANT_GRANT 0
#endif

/* The timestamp lb of node n's next event (STOP if none before it): no callback, hence no
 * event emission, happens before it. Then a grant on each event output whose sinks ask for
 * no more than lb. */
inline grant_step() {
  lb = STOP;
  ii = 0;
  do
  :: ii < OUT_HI(n) - OUT_LO(n) ->
     if
     :: !OUT_EV(OUT_LO(n) + ii) && S[ii] < lb -> lb = S[ii]
     :: else -> skip
     fi;
     ii++
  :: else -> break
  od;
  ii = 0;
  do
  :: ii < IN_HI(n) - IN_LO(n) ->
     if
     :: !IN_EV(IN_LO(n) + ii) -> r = T[ii]
     :: IN_EV(IN_LO(n) + ii) && len(B[IN_LO(n) + ii]) > 0 -> B[IN_LO(n) + ii]?<r>
     :: IN_EV(IN_LO(n) + ii) && len(B[IN_LO(n) + ii]) == 0 ->
        r = (H[ii] > gr[IN_SRC(IN_LO(n) + ii)] -> H[ii] : gr[IN_SRC(IN_LO(n) + ii)])
     fi;
     if
     :: r < lb -> lb = r
     :: else -> skip
     fi;
     ii++
  :: else -> break
  od;
  ii = 0;
  do
  :: ii < OUT_HI(n) - OUT_LO(n) ->
     if
     :: OUT_EV(OUT_LO(n) + ii) ->
        r = NOREQ;
        jj = 0;
        do
        :: jj < NIN ->
           if
           :: (OUT_SINKS(OUT_LO(n) + ii) & (1 << jj)) != 0 ->
              fresh[jj] = 0;
              if
              :: req[jj] != NOREQ && req[jj] > G[ii] && req[jj] < r -> r = req[jj]
              :: else -> skip
              fi
           :: else -> skip
           fi;
           jj++
        :: else -> break
        od;
        if
        :: r != NOREQ && r <= lb && lb > G[ii] ->
           G[ii] = lb;
           gr[OUT_LO(n) + ii] = lb + MUTANT_GRANT;
           printf("MSC: %e grants %e t=%d\n", NODE_NAME(n), OUT_NAME(OUT_LO(n) + ii), lb)
        :: else -> skip
        fi
     :: else -> skip
     fi;
     ii++
  :: else -> break
  od;
  ii = 0; jj = 0; r = 0
}
#endif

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

#ifdef EVENTS
/* SERVE for an event message (Ev); labels are per macro use, so these carry none. */
#define EVSERVE(j)                                                                       \
  :: atomic { (alpha & (1 << (j))) != 0 && len(B[j]) < IN_CAP(j) ->                       \
       B[j]!msg;                                                                         \
       alpha = alpha & ~(1 << (j));                                                      \
       printf("MSC: %e emits %e t=%d to %e (event)\n", NODE_NAME(n), OUT_NAME(gk), msg,   \
              NODE_NAME(IN_NODE(j))) }
#endif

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
#ifdef EVENTS
  byte H[MAXIN];    /* event inputs: horizon */
  byte G[MAXOUT];   /* event outputs: last grant or message */
  byte lb, r, need, cbt, ii, jj, bin;
  bool grant = 1;   /* the grant rule: no message below a grant */
#endif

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
#ifdef EVENTS
    /* An event output is never selected (S = STOP); it grants from its start. An event
     * input has no T (STOP: every check on T skips it) but a horizon. */
    i = 0;
    do
    :: i < OUT_HI(n) - OUT_LO(n) ->
       if
       :: OUT_EV(OUT_LO(n) + i) -> G[i] = S[i]; S[i] = STOP
       :: else -> skip
       fi;
       i++
    :: else -> break
    od;
    i = 0;
    do
    :: i < IN_HI(n) - IN_LO(n) ->
       if
       :: IN_EV(IN_LO(n) + i) -> H[i] = T[i]; T[i] = STOP
       :: else -> skip
       fi;
       i++
    :: else -> break
    od;
#endif
    i = 0
  };

Wa:
  /* Wait: select the non-ended event with the smallest key. Choosing an output is edge
   * be (guard: min key is an output), choosing an input is edge bc. Ended events
   * (timestamp >= STOP) are never selected. Only node-local data is read.
   * (The one-option `if` only carries the label: Spin refuses a goto onto a d_step.) */
  if
  :: d_step {
#ifdef EVENTS
    grant_step();
#endif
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
#ifdef EVENTS
       if
       :: IN_EV(IN_LO(n) + i) ->
          if
          :: len(B[IN_LO(n) + i]) > 0 -> B[IN_LO(n) + i]?<r>; key = EV_IN
          :: else ->  /* empty: the horizon follows the grants */
             if
             :: gr[IN_SRC(IN_LO(n) + i)] > H[i] -> H[i] = gr[IN_SRC(IN_LO(n) + i)]
             :: else -> skip
             fi;
             r = H[i]; key = EV_RQ
          fi;
          if
          :: r < STOP && KEY(r, 1) < best -> best = KEY(r, 1); kind = key; m = i
          :: else -> skip
          fi;
          r = 0
       :: else -> skip
       fi;
#endif
       i++
    :: else -> break
    od;
    i = 0; key = 0; best = 0
  }
  fi;
  if
  :: kind == EV_OUT -> goto Em
#ifdef EVENTS
  :: kind == EV_RQ -> goto Rq
  :: kind == EV_IN && IN_EV(IN_LO(n) + m) -> goto CoEv
  :: kind == EV_IN && !IN_EV(IN_LO(n) + m) -> goto Co
#else
  :: kind == EV_IN -> goto Co
#endif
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
#ifdef EVENTS
       cbt = S[m];
#endif
       S[m] = msg;
       P[m] = (P[m] + 1) % OUT_NP(gk);
       msg = 0
     };
#ifdef EVENTS
     goto Ev
#else
     goto Wa
#endif
#ifdef POLLING
  :: alpha != 0 && POLL_BLOCKED -> skip   /* no unserved sink has room: busy-wait */
#endif
#ifdef EVENTS
  :: REQ_CHANGED(n) -> d_step { grant_step() }  /* blocked, it still answers requests */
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
#ifdef EVENTS
  if
  :: len(B[gk]) > 0 -> skip
  :: REQ_CHANGED(n) -> d_step { grant_step() }; goto Co  /* blocked, it still grants */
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
#ifdef EVENTS
  cbt = lastc;
  goto Ev;

CoEv:
  /* Consume the front message of event input m at t. grant: never below its horizon (a
   * grant its source gave, or an earlier message). */
  gk = IN_LO(n) + m;
  atomic {
    B[gk]?nxt;
    assert(nxt < STOP);
    assert(grant && nxt >= H[m]);
    assert(rule1 && nxt >= lastc);
    assert(rule2 && nxt >= lastp && nxt > lasto);
    printf("MSC: %e consumes %e t=%d (event)\n", NODE_NAME(n), OUT_NAME(IN_SRC(gk)), nxt);
    lastc = nxt;
    H[m] = nxt;
    cbt = nxt;
    nxt = 0
  };
progress_ev:
  skip;
  goto Ev;

Rq:
  /* Event input m holds the node back: ask its source for the timestamp needed to pass
   * the node's smallest other key (best, input index bin, 255 for an output), or for what
   * the sinks of the node's own event outputs ask of it, if less. */
  gk = IN_LO(n) + m;
  d_step {
    best = NOKEY; bin = 255;
    i = 0;
    do
    :: i < OUT_HI(n) - OUT_LO(n) ->
       if
       :: S[i] < STOP && OUT_KEY(S[i], OUT_OBS(OUT_LO(n) + i)) < best ->
          best = OUT_KEY(S[i], OUT_OBS(OUT_LO(n) + i)); bin = 255
       :: else -> skip
       fi;
       i++
    :: else -> break
    od;
    i = 0;
    do
    :: i < IN_HI(n) - IN_LO(n) ->
       if
       :: !IN_EV(IN_LO(n) + i) -> r = T[i]
       :: IN_EV(IN_LO(n) + i) && len(B[IN_LO(n) + i]) > 0 -> B[IN_LO(n) + i]?<r>
       :: IN_EV(IN_LO(n) + i) && len(B[IN_LO(n) + i]) == 0 -> r = STOP
       fi;
       if
       :: r < STOP && KEY(r, 1) < best -> best = KEY(r, 1); bin = i
       :: else -> skip
       fi;
       i++
    :: else -> break
    od;
    if
    :: best == NOKEY -> need = STOP
    :: best != NOKEY && best % 3 == 0 -> need = best / 3
    :: best != NOKEY && best % 3 == 1 -> need = (bin < m -> best / 3 : best / 3 + 1)
    :: best != NOKEY && best % 3 == 2 -> need = best / 3 + 1
    fi;
    i = 0;
    do
    :: i < OUT_HI(n) - OUT_LO(n) ->
       if
       :: OUT_EV(OUT_LO(n) + i) ->
          jj = 0;
          do
          :: jj < NIN ->
             if
             :: (OUT_SINKS(OUT_LO(n) + i) & (1 << jj)) != 0 && req[jj] != NOREQ &&
                req[jj] > G[i] && req[jj] > H[m] && req[jj] < need -> need = req[jj]
             :: else -> skip
             fi;
             jj++
          :: else -> break
          od;
          jj = 0
       :: else -> skip
       fi;
       i++
    :: else -> break
    od;
    if
    :: need > STOP -> need = STOP
    :: else -> skip
    fi;
    assert(need > H[m]);
    if
    :: req[gk] != need -> req[gk] = need; fresh[gk] = 1
    :: else -> skip
    fi;
    i = 0; r = 0; best = 0; bin = 0
  };
  /* Wait for an answer (a message or a grant), or for a request to pass on or answer. */
  if
  :: len(B[gk]) > 0 || gr[IN_SRC(gk)] > H[m] || REQ_CHANGED(n) -> goto Wa
  fi;

Ev:
  /* After a callback at cbt: each event output of the node emits at cbt, or not. */
  ii = 0;
  do
  :: ii < OUT_HI(n) - OUT_LO(n) ->
     if
     :: OUT_EV(OUT_LO(n) + ii) ->
        if
        :: skip  /* nothing this time */
        :: d_step {
             assert(grant && cbt >= G[ii]);
             m = ii; gk = OUT_LO(n) + ii;
             alpha = OUT_SINKS(gk);
             msg = cbt;
             G[ii] = cbt;
             if
             :: cbt > lastp -> lastp = cbt
             :: else -> skip
             fi
           };
           do
           EV_SERVE_OPTIONS
           :: alpha == 0 -> break
           od
        fi
     :: else -> skip
     fi;
     ii++
  :: else -> break
  od;
  ii = 0; cbt = 0; msg = 0;
  goto Wa;
#else
  goto Wa;
#endif

Done:
  /* Every event ended. Rule 4 (nothing lost): every message enqueued for this node was
   * consumed, since a source never emits at S >= STOP. The last node to end checks the
   * whole system: all buffers empty and every T_j equal to the final S of its source. */
  i = 0;
  d_step {
#ifdef EVENTS
    /* The last grant: a node that ended emits nothing more. */
    do
    :: i < OUT_HI(n) - OUT_LO(n) ->
       if
       :: OUT_EV(OUT_LO(n) + i) -> gr[OUT_LO(n) + i] = STOP; G[i] = STOP
       :: else -> skip
       fi;
       i++
    :: else -> break
    od;
    i = 0;
#endif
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
