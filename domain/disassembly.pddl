; unfasten: removing hexagonal screws and nuts from an EV battery pack.
;
; The source of truth for the planner's actions and predicates. Every action
; has a primitive registered under its name, every predicate a grounding
; function (a test checks both ways). Requirements are kept to what every
; installed classical engine reads: STRIPS, typing, negative preconditions.
;
; The socket path (screws, and torqued nuts with a deep socket):  locate ->
; mate -> insert -> (probe | fumble | search -> re-insert) -> unfasten -> deposit;
; a socket whose descent met something over the head withdraws (the target is
; no longer known clear) and the head is looked at, or pushed clear, again.
; The tool works on one fastener at a time: mate/explore commit it, deposit
; or retract free it, and only an idle tool may locate, push or be changed.
; The finger path (nuts within the fingers' torque): locate -> explore -> grasp
; -> unfasten -> deposit. Which tool may turn which fastener is a fact of the
; drawing, (turns ?t ?f), from its expected torque and the rack's capacities
; (domain/tool_rack.py); mate and explore choose the tool. Fingers that slip
; round a nut leave it to a socket: release opens them and backs off. Obstacles are cleared
; by push. A fastener that cannot be removed (or that no tool can turn) is
; handed over to a person (it then counts as done, never removed).
;
; Sensing actions (locate, explore, probe) have optimistic effects: the loop
; re-grounds after every action and replans from what was observed.
(define (domain unfasten-disassembly)
  (:requirements :strips :typing :negative-preconditions)
  (:types tool fastener obstacle - object)
  (:constants nut-runner high-torque-runner deep-socket-runner gripper - tool)
  (:predicates
    ; ?f is a hex screw (bolt head up) (pack drawing, static)
    (is-screw ?f - fastener)
    ; ?f is a hex nut on a stud (pack drawing, static)
    (is-nut ?f - fastener)
    ; tool ?t fits ?f and gives its expected torque (drawing + tool rack, static)
    (turns ?t - tool ?f - fastener)
    ; ?t is the end effector on the arm's flange (tool-changer sensor)
    (mounted ?t - tool)
    ; the mounted tool holds no loose fastener (socket load / gripper width)
    (hand-empty)
    ; the mounted tool is committed to no fastener (free to move, locate, change)
    (tool-idle)
    ; the mounted tool is committed to ?f: aimed at, in contact with or gripping it
    (committed ?f - fastener)
    ; ?f is off its thread and held in the mounted tool
    (holding ?f - fastener)
    ; ?f's pose is estimated with variance below threshold (camera + Kalman loop)
    (located ?f - fastener)
    ; nothing lies over ?f (neural obstacle predicate on the camera image)
    (target-clear ?f - fastener)
    ; obstacle ?o lies over ?f (geometric: obstacle footprint over the fastener's axis)
    (obstructs ?o - obstacle ?f - fastener)
    ; the nut-runner axis is aligned above fastener ?f (target_aim of the paper)
    (aimed ?f - fastener)
    ; the sleeve is down on screw ?f: axial spring compression above contact threshold
    (engaged ?f - fastener)
    ; contact state success: the socket surrounds the head (eq. 7, C_s below threshold)
    (clamped ?f - fastener)
    ; contact state part: the sleeve rim rests on the head (eq. 7, C_s above threshold)
    (part-clamped ?f - fastener)
    ; contact state lost: the sleeve is on the pack surface, off the screw (eq. 10)
    (lost ?f - fastener)
    ; a force-based re-estimate of screw ?f exists (eq. 12), newer than the last insert
    (repositioned ?f - fastener)
    ; the nut's pose is refined by tactile exploration (Algorithm 1, tactile paper)
    (explored ?f - fastener)
    ; the gripper fingers hold the nut's flats (Algorithm 2, tactile paper)
    (grasped ?f - fastener)
    ; the tool holds ?f so that turning the tool turns ?f (clamped screw or grasped nut)
    (secured ?f - fastener)
    ; ?f has travelled its engaged length and is off the thread
    (unfastened ?f - fastener)
    ; ?f lies in the parts bin (bin sensor)
    (removed ?f - fastener)
    ; ?f needs a person: a fault was observed or its retry budget is spent
    (needs-person ?f - fastener)
    ; ?f has been handed over to a person, with the reason in the trace
    (handed-over ?f - fastener)
    ; ?f is finished: removed or handed over
    (done ?f - fastener))

  (:action change-tool
    :parameters (?from - tool ?to - tool)
    :precondition (and (mounted ?from) (not (mounted ?to)) (hand-empty) (tool-idle))
    :effect (and (not (mounted ?from)) (mounted ?to)))

  ; sensing: detection + RANSAC normal + Kalman loop (neurosymbolic §III.B, vision §2)
  (:action locate
    :parameters (?f - fastener)
    :precondition (and (tool-idle) (not (located ?f)) (not (done ?f)) (not (needs-person ?f)))
    :effect (and (located ?f) (target-clear ?f)))

  (:action push
    :parameters (?o - obstacle ?f - fastener)
    :precondition (and (tool-idle) (hand-empty) (located ?f) (obstructs ?o ?f) (not (done ?f)))
    :effect (and (not (obstructs ?o ?f)) (target-clear ?f)))

  ; commits a nut-runner of the rack that turns ?s (the planner chooses which; not the fingers)
  (:action mate
    :parameters (?t - tool ?s - fastener)
    :precondition (and (mounted ?t) (not (mounted gripper)) (turns ?t ?s) (hand-empty) (tool-idle)
                       (located ?s) (target-clear ?s) (not (needs-person ?s)) (not (done ?s)))
    :effect (and (aimed ?s) (committed ?s) (not (tool-idle))))

  (:action insert
    :parameters (?s - fastener)
    :precondition (and (committed ?s) (aimed ?s) (target-clear ?s) (not (engaged ?s))
                       (not (repositioned ?s)) (not (needs-person ?s)))
    :effect (and (engaged ?s) (clamped ?s) (secured ?s)))

  ; sensing: the active +-x/+-y probe decides the contact state when it is unknown
  (:action probe
    :parameters (?s - fastener)
    :precondition (and (committed ?s) (engaged ?s) (target-clear ?s) (not (clamped ?s))
                       (not (part-clamped ?s)) (not (lost ?s)) (not (needs-person ?s)))
    :effect (and (clamped ?s) (secured ?s)))

  (:action fumble
    :parameters (?s - fastener)
    :precondition (and (committed ?s) (engaged ?s) (part-clamped ?s) (target-clear ?s)
                       (not (needs-person ?s)))
    :effect (and (not (part-clamped ?s)) (clamped ?s) (secured ?s)))

  (:action search
    :parameters (?s - fastener)
    :precondition (and (committed ?s) (engaged ?s) (lost ?s) (target-clear ?s) (not (needs-person ?s)))
    :effect (and (not (lost ?s)) (not (engaged ?s)) (repositioned ?s)))

  (:action re-insert
    :parameters (?s - fastener)
    :precondition (and (committed ?s) (repositioned ?s) (target-clear ?s) (not (needs-person ?s)))
    :effect (and (not (repositioned ?s)) (engaged ?s) (clamped ?s) (secured ?s)))

  ; sensing: tactile exploration of the nut with the fingertips (Algorithm 1)
  (:action explore
    :parameters (?n - fastener)
    :precondition (and (is-nut ?n) (mounted gripper) (turns gripper ?n) (hand-empty) (tool-idle)
                       (located ?n) (target-clear ?n) (not (needs-person ?n)) (not (done ?n)))
    :effect (and (explored ?n) (committed ?n) (not (tool-idle))))

  (:action grasp
    :parameters (?n - fastener)
    :precondition (and (is-nut ?n) (committed ?n) (explored ?n) (not (grasped ?n))
                       (turns gripper ?n) (target-clear ?n) (not (needs-person ?n)))
    :effect (and (grasped ?n) (secured ?n)))

  (:action unfasten
    :parameters (?f - fastener)
    :precondition (and (committed ?f) (secured ?f) (hand-empty) (not (needs-person ?f)))
    :effect (and (unfastened ?f) (holding ?f) (not (hand-empty)) (not (secured ?f))
                 (not (clamped ?f)) (not (engaged ?f)) (not (grasped ?f)) (not (aimed ?f))))

  (:action deposit
    :parameters (?f - fastener)
    :precondition (and (holding ?f) (committed ?f))
    :effect (and (not (holding ?f)) (hand-empty) (removed ?f) (done ?f)
                 (not (committed ?f)) (tool-idle)))

  ; back the tool off a fastener that needs a person, so that it can be handed over
  (:action retract
    :parameters (?f - fastener)
    :precondition (and (committed ?f) (needs-person ?f) (hand-empty))
    :effect (and (not (committed ?f)) (tool-idle) (not (aimed ?f)) (not (engaged ?f))
                 (not (secured ?f)) (not (clamped ?f)) (not (part-clamped ?f)) (not (lost ?f))
                 (not (repositioned ?f)) (not (grasped ?f))))

  ; back the socket off a head whose touch says (or may say) something lies over it, to clear
  ; that and look again; every contact action above needs the target clear
  (:action withdraw
    :parameters (?f - fastener)
    :precondition (and (committed ?f) (hand-empty) (not (target-clear ?f)) (not (needs-person ?f)))
    :effect (and (not (committed ?f)) (tool-idle) (not (aimed ?f)) (not (engaged ?f))
                 (not (secured ?f)) (not (clamped ?f)) (not (part-clamped ?f)) (not (lost ?f))
                 (not (repositioned ?f)) (not (grasped ?f))))

  ; open the fingers and back off a nut they no longer turn (they slipped round it), so that
  ; a socket of the rack can
  (:action release
    :parameters (?n - fastener)
    :precondition (and (committed ?n) (mounted gripper) (not (turns gripper ?n)) (hand-empty)
                       (not (needs-person ?n)))
    :effect (and (not (committed ?n)) (tool-idle) (not (grasped ?n)) (not (secured ?n))))

  (:action hand-over
    :parameters (?f - fastener)
    :precondition (and (needs-person ?f) (not (committed ?f)) (not (done ?f)))
    :effect (and (handed-over ?f) (done ?f))))
