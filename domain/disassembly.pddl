; unfasten: removing hexagonal screws and nuts from an EV battery pack.
;
; The source of truth for the planner's actions and predicates. Every action
; has a primitive registered under its name, every predicate a grounding
; function (a test checks both ways). Requirements are kept to what every
; installed classical engine reads: STRIPS, typing, negative preconditions.
;
; Screws follow the nut-runner path:  locate -> mate -> insert -> (probe |
; fumble | search -> re-insert) -> unfasten -> deposit.
; Nuts follow the gripper path:       locate -> explore -> grasp -> unfasten
; -> deposit. Obstacles are cleared by push. A fastener that cannot be
; removed is handed over to a person (it then counts as done, never removed).
;
; Sensing actions (locate, explore, probe) have optimistic effects: the loop
; re-grounds after every action and replans from what was observed.
(define (domain unfasten-disassembly)
  (:requirements :strips :typing :negative-preconditions)
  (:types
    tool fastener obstacle - object
    screw nut - fastener)
  (:constants nut-runner gripper - tool)
  (:predicates
    ; ?t is the end effector on the arm's flange (tool-changer sensor)
    (mounted ?t - tool)
    ; the mounted tool holds no loose fastener (socket load / gripper width)
    (hand-empty)
    ; ?f is off its thread and held in the mounted tool
    (holding ?f - fastener)
    ; ?f's pose is estimated with variance below threshold (camera + Kalman loop)
    (located ?f - fastener)
    ; nothing lies over ?f (neural obstacle predicate on the camera image)
    (target-clear ?f - fastener)
    ; obstacle ?o lies over ?f (geometric: obstacle footprint over the fastener's axis)
    (obstructs ?o - obstacle ?f - fastener)
    ; the nut-runner axis is aligned above screw ?f (target_aim of the paper)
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
    :precondition (and (mounted ?from) (not (mounted ?to)) (hand-empty))
    :effect (and (not (mounted ?from)) (mounted ?to)))

  ; sensing: YOLO-style detection + RANSAC normal + Kalman loop (neurosymbolic §III.B)
  (:action locate
    :parameters (?f - fastener)
    :precondition (and (not (located ?f)) (not (done ?f)) (not (needs-person ?f)))
    :effect (and (located ?f) (target-clear ?f)))

  (:action push
    :parameters (?o - obstacle ?f - fastener)
    :precondition (and (hand-empty) (located ?f) (obstructs ?o ?f) (not (done ?f)))
    :effect (and (not (obstructs ?o ?f)) (target-clear ?f)))

  (:action mate
    :parameters (?s - screw)
    :precondition (and (mounted nut-runner) (hand-empty) (located ?s) (target-clear ?s)
                       (not (aimed ?s)) (not (needs-person ?s)) (not (done ?s)))
    :effect (aimed ?s))

  (:action insert
    :parameters (?s - screw)
    :precondition (and (mounted nut-runner) (aimed ?s) (not (engaged ?s)) (not (needs-person ?s)))
    :effect (and (engaged ?s) (clamped ?s) (secured ?s)))

  ; sensing: the active +-x/+-y probe decides the contact state when it is unknown
  (:action probe
    :parameters (?s - screw)
    :precondition (and (mounted nut-runner) (engaged ?s) (not (clamped ?s))
                       (not (part-clamped ?s)) (not (lost ?s)) (not (needs-person ?s)))
    :effect (and (clamped ?s) (secured ?s)))

  (:action fumble
    :parameters (?s - screw)
    :precondition (and (mounted nut-runner) (engaged ?s) (part-clamped ?s) (not (needs-person ?s)))
    :effect (and (not (part-clamped ?s)) (clamped ?s) (secured ?s)))

  (:action search
    :parameters (?s - screw)
    :precondition (and (mounted nut-runner) (engaged ?s) (lost ?s) (not (needs-person ?s)))
    :effect (and (not (lost ?s)) (not (engaged ?s)) (repositioned ?s)))

  (:action re-insert
    :parameters (?s - screw)
    :precondition (and (mounted nut-runner) (repositioned ?s) (not (needs-person ?s)))
    :effect (and (not (repositioned ?s)) (engaged ?s) (clamped ?s) (secured ?s)))

  ; sensing: tactile exploration of the nut with the fingertips
  (:action explore
    :parameters (?n - nut)
    :precondition (and (mounted gripper) (hand-empty) (located ?n) (target-clear ?n)
                       (not (explored ?n)) (not (needs-person ?n)) (not (done ?n)))
    :effect (explored ?n))

  (:action grasp
    :parameters (?n - nut)
    :precondition (and (mounted gripper) (hand-empty) (explored ?n) (not (grasped ?n))
                       (not (needs-person ?n)))
    :effect (and (grasped ?n) (secured ?n)))

  (:action unfasten
    :parameters (?f - fastener)
    :precondition (and (secured ?f) (hand-empty) (not (needs-person ?f)))
    :effect (and (unfastened ?f) (holding ?f) (not (hand-empty)) (not (secured ?f))
                 (not (clamped ?f)) (not (engaged ?f)) (not (grasped ?f)) (not (aimed ?f))))

  (:action deposit
    :parameters (?f - fastener)
    :precondition (holding ?f)
    :effect (and (not (holding ?f)) (hand-empty) (removed ?f) (done ?f)))

  (:action hand-over
    :parameters (?f - fastener)
    :precondition (and (needs-person ?f) (not (done ?f)))
    :effect (and (handed-over ?f) (done ?f) (not (aimed ?f)) (not (engaged ?f))
                 (not (secured ?f)) (not (clamped ?f)) (not (grasped ?f)))))
