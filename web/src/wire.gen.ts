// Generated from server/console/schemas.py by `python -m server.console.typegen` (make run / make test): do not edit.

/**
 * A home robot's field position (the paper's "robot's position").
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Role".
 */
export type Role = "goalie" | "defender" | "left_wing" | "right_wing" | "centre";
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "RunState".
 */
export type RunState = "running" | "paused" | "halted";
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Mode".
 */
export type Mode = "attack" | "defend";
/**
 * The paper's three robot commands (radio frame v1 cmd 0, 1, 2).
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Command".
 */
export type Command = "halt" | "goto" | "kick";
/**
 * A robot's health as the planner's monitor judges it (``server.maps.health``).
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "RobotHealth".
 */
export type RobotHealth = "ok" | "suspect" | "locked" | "failed" | "kick_ineffective";

/**
 * Every message of the console's HTTP and WebSocket contract, by name.
 */
export interface Wire {
  ApplyIn: ApplyIn;
  BookmarkIn: BookmarkIn;
  CalibrationInfo: CalibrationInfo;
  CalibrationSaved: CalibrationSaved;
  ControlOut: ControlOut;
  DashboardInfo: DashboardInfo;
  Event: Event;
  EventsOut: EventsOut;
  FailureIn: FailureIn;
  FieldDetail: FieldDetail;
  FrameBody: FrameBody;
  FrameOut: FrameOut;
  Health: Health;
  Hello: Hello;
  HomographyIn: HomographyIn;
  HomographyOut: HomographyOut;
  MatchSettingsIn: MatchSettingsIn;
  ParamsLog: ParamsLog;
  ParamsOut: ParamsOut;
  ParamsUpdate: ParamsUpdate;
  PresetSaved: PresetSaved;
  Presets: Presets;
  RecordingsOut: RecordingsOut;
  ReplayHello: ReplayHello;
  ReplayStatus: ReplayStatus;
  ResetIn: ResetIn;
  SamplesIn: SamplesIn;
  SamplesOut: SamplesOut;
  SaveIn: SaveIn;
  SeriesOut: SeriesOut;
  Session: Session;
  State: State;
  StreamError: StreamError;
  Subscribe: Subscribe;
  Subscribed: Subscribed;
  TuneIn: TuneIn;
  TuneStatus: TuneStatus;
  WhatIfIn: WhatIfIn;
  WhatIfOut: WhatIfOut;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "ApplyIn".
 */
export interface ApplyIn {
  calibration: {
    [k: string]: unknown;
  };
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "BookmarkIn".
 */
export interface BookmarkIn {
  t_ns: number;
  label?: string;
}
/**
 * The calibration in use, its colour classes, the field's preset points, saved files.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "CalibrationInfo".
 */
export interface CalibrationInfo {
  calibration: {
    [k: string]: unknown;
  };
  /**
   * @minItems 2
   * @maxItems 2
   */
  image_size: [number, number];
  classes: ColourClass[];
  field_points: FieldPoint[];
  saved: string[];
  has_frame: boolean;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "ColourClass".
 */
export interface ColourClass {
  name: string;
  /**
   * @minItems 3
   * @maxItems 3
   */
  bgr: [number, number, number];
  blob: boolean;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "FieldPoint".
 */
export interface FieldPoint {
  name: string;
  x_m: number;
  y_m: number;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "CalibrationSaved".
 */
export interface CalibrationSaved {
  name: string;
  file: string;
  bytes: number;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "ControlOut".
 */
export interface ControlOut {
  state: string;
  coordination: boolean;
  sim: SimState | null;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "SimState".
 */
export interface SimState {
  paused: boolean;
  speed: number;
  opponents: string;
  failed: number[];
  clock_s: number;
  goals_for: number;
  goals_against: number;
  holding: boolean;
  truth: WorldSnapshot;
}
/**
 * A world in the snapshot form of DESIGN.md §3 (``server.snapshot.world_to_dict``), metres.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "WorldSnapshot".
 */
export interface WorldSnapshot {
  field: FieldInfo;
  ball: Point | null;
  home: HomeSnapshot[];
  opponents: Point[];
}
/**
 * The field and the planner's grid over it (``server.field.FieldSpec``).
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "FieldInfo".
 */
export interface FieldInfo {
  length_m: number;
  width_m: number;
  goal_width_m: number;
  goal_depth_m: number;
  nx: number;
  ny: number;
  defence_depth_m?: number;
  defence_width_m?: number;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Point".
 */
export interface Point {
  x: number;
  y: number;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "HomeSnapshot".
 */
export interface HomeSnapshot {
  id: number;
  x: number;
  y: number;
  theta: number;
  role: Role;
}
/**
 * The dashboard's settings: opposition presets, speed bound, the 3D view's address.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "DashboardInfo".
 */
export interface DashboardInfo {
  version: string;
  opponents: string[];
  max_speed: number;
  simulator: boolean;
  viser_url: string | null;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Event".
 */
export interface Event {
  t_ns: number;
  kind: string;
  detail: string;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "EventsOut".
 */
export interface EventsOut {
  events: Event[];
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "FailureIn".
 */
export interface FailureIn {
  /**
   * true: the robot stops obeying and stands still
   */
  failed: boolean;
}
/**
 * One working field of a tick, exactly (``GET /api/fields``), for the hover probe.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "FieldDetail".
 */
export interface FieldDetail {
  key: string;
  seq: number;
  chosen: [number, number] | null;
  total: number[][];
  elements: {
    [k: string]: number[][];
  };
}
/**
 * The JSON part of a binary stream frame (built as a dict by ``server.console.wire``, which a
 * test proves equal to this model's JSON). Keys the tick does not have are left out.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "FrameBody".
 */
export interface FrameBody {
  type: "frame";
  seq: number;
  t_ns: number;
  state: RunState;
  sent: boolean;
  coordination: boolean;
  world: FrameWorld;
  plan: FramePlan | null;
  loop_hz: number;
  timings: {
    /**
     * @minItems 3
     * @maxItems 3
     */
    [k: string]: [number, number, number];
  };
  vision: VisionHealth;
  radio: FrameRadio;
  sim?: FrameSim | null;
  events?: Event[] | null;
  chosen?: {
    /**
     * @minItems 2
     * @maxItems 2
     */
    [k: string]: [number, number];
  } | null;
}
/**
 * What vision saw, in integer millimetres and milliradians.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "FrameWorld".
 */
export interface FrameWorld {
  ball: [number, number] | null;
  home: [number, number, number, number, Role][];
  opponents: [number, number][];
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "FramePlan".
 */
export interface FramePlan {
  mode: Mode;
  kicker: number | null;
  robots: [number, Command, number, number, RobotHealth, Role][];
  elapsed_us: number;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "VisionHealth".
 */
export interface VisionHealth {
  status: string;
  error: string | null;
  detect_us: number;
  home_seen: number;
  ball_seen: boolean;
  stale: boolean;
  fresh_frames: number;
  frame_errors: number;
  source_ended: boolean;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "FrameRadio".
 */
export interface FrameRadio {
  link_up: boolean;
  frames_per_s: number;
  frames_sent: number;
  dropped_stale: number;
  last_error: string | null;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "FrameSim".
 */
export interface FrameSim {
  paused: boolean;
  speed: number;
  opponents: string;
  failed: number[];
  clock_s: number;
  /**
   * @minItems 2
   * @maxItems 2
   */
  score: [number, number];
  holding: boolean;
}
/**
 * The newest recorded tick at or before a time.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "FrameOut".
 */
export interface FrameOut {
  t_ns: number;
  seq: number;
  world: WorldSnapshot;
  plan: PlanSnapshot | null;
  params: {
    [k: string]: number;
  };
  state: RunState;
  events: Event[];
}
/**
 * The Plan object of DESIGN.md §3 (``server.snapshot.plan_to_dict``).
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "PlanSnapshot".
 */
export interface PlanSnapshot {
  mode: Mode;
  kicker: number | null;
  robots: RobotPlanSnapshot[];
  elapsed_us: number;
  notes?: string[] | null;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "RobotPlanSnapshot".
 */
export interface RobotPlanSnapshot {
  id: number;
  role: Role;
  command: Command;
  target: Point;
  health: RobotHealth;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Health".
 */
export interface Health {
  status: "ok" | "degraded";
  reasons?: string[];
  version: string;
  source: string;
  radio: string;
  state: string;
  loop_hz: number;
  ticks: number;
  vision_stale: boolean;
  radio_link_up: boolean;
  loop_alive: boolean;
  loop_errors: number;
  recording: string | null;
  recorder?: RecorderHealth | null;
  alarms?: string[];
  mode?: "live" | "review";
  uptime_s: number;
  stream_clients: number;
  stream_lagging: number;
  league?: LeagueHealth | null;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "RecorderHealth".
 */
export interface RecorderHealth {
  status: "recording" | "failed" | "closed";
  path: string | null;
  written: number;
  dropped: number;
  alarm: string | null;
}
/**
 * League vision and the referee (``--source ssl``, docs/league.md).
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "LeagueHealth".
 */
export interface LeagueHealth {
  vision: MessageCounts;
  referee: MessageCounts | null;
  tracked_frames: number;
  cameras: number[];
  gate: "halt" | "stop" | "play";
  command: string | null;
  stage: string | null;
  field_from_geometry: boolean;
}
/**
 * What a league receiver made of its datagrams.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "MessageCounts".
 */
export interface MessageCounts {
  received: number;
  decoded: number;
  dropped: {
    [k: string]: number;
  };
  last_error: string | null;
}
/**
 * The first WebSocket message (text): what the frames that follow describe.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Hello".
 */
export interface Hello {
  type: "hello";
  protocol: number;
  field: FieldInfo;
  params: ParamSpecOut[];
  fields: FieldCatalogue;
  frame_format: string;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "ParamSpecOut".
 */
export interface ParamSpecOut {
  name: string;
  group: string;
  value: number;
  default: number;
  min: number;
  max: number;
  step: number;
  unit: string;
  help: string;
}
/**
 * The working fields a client may subscribe to, and their elements.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "FieldCatalogue".
 */
export interface FieldCatalogue {
  kinds: ("action_selection" | "kick_to" | "attack_goto" | "defend_goto")[];
  per_robot: ("action_selection" | "kick_to" | "attack_goto" | "defend_goto")[];
  robots: number[];
  elements: {
    [k: string]: string[];
  };
  key: string;
  subscribe: Subscribe;
}
/**
 * Client to server (text): replace this client's working-field subscriptions.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Subscribe".
 */
export interface Subscribe {
  type: "subscribe";
  fields: string[];
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "HomographyIn".
 */
export interface HomographyIn {
  /**
   * @minItems 4
   * @maxItems 64
   */
  points: [PointPair, PointPair, PointPair, PointPair, ...PointPair[]];
  apply?: boolean;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "PointPair".
 */
export interface PointPair {
  /**
   * @minItems 2
   * @maxItems 2
   */
  px: [number, number];
  /**
   * @minItems 2
   * @maxItems 2
   */
  field_m: [number, number];
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "HomographyOut".
 */
export interface HomographyOut {
  homography: number[][];
  error_m: number;
  residuals_m: number[];
  applied: boolean;
  calibration: {
    [k: string]: unknown;
  };
}
/**
 * Simulator match settings; give any of them. Speed and opponents need the simulator.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "MatchSettingsIn".
 */
export interface MatchSettingsIn {
  speed?: number | null;
  coordination?: boolean | null;
  opponents?: ("stationary" | "stationary-wall" | "stationary-spread" | "none" | "chaser") | null;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "ParamsLog".
 */
export interface ParamsLog {
  rev: number;
  entries: ParamLogEntry[];
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "ParamLogEntry".
 */
export interface ParamLogEntry {
  rev: number;
  t_ns: number;
  age_s: number;
  by: string;
  changes: {
    /**
     * @minItems 2
     * @maxItems 2
     */
    [k: string]: [number, number];
  };
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "ParamsOut".
 */
export interface ParamsOut {
  params: ParamSpecOut[];
}
/**
 * A partial update {name: value}; all or nothing, applied on the next tick.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "ParamsUpdate".
 */
export interface ParamsUpdate {
  /**
   * base field height at the home goal line; 0 at the opponent's [u; group base]
   */
  base_ramp_height?: number;
  /**
   * extra height at the opponent goal-line corners [u; group base]
   */
  base_corner_height?: number;
  /**
   * reach of the raised goal-line corners [m; group base]
   */
  base_corner_radius_m?: number;
  /**
   * peak of an opponent's region in the kick-to field [u; group kick_to]
   */
  kick_opponent_height?: number;
  /**
   * radius of an opponent's region in the kick-to field [m; group kick_to]
   */
  kick_opponent_radius_m?: number;
  /**
   * weight of high value continuation from the ball [no unit; group kick_to]
   */
  kick_continuation_gain?: number;
  /**
   * distance-from-ball dish (per m squared), kick-to field [u/m^2; group kick_to]
   */
  kick_dish_per_m2?: number;
  /**
   * distance-from-ball cone (per m), kick-to field [u/m; group kick_to]
   */
  kick_dish_slope_per_m?: number;
  /**
   * weight of the base field's rise on the line back from the ball (behind the ball) [no unit; group kick_to]
   */
  kick_behind_gain?: number;
  /**
   * penalty on a kick straight back towards our goal line (scaled by how backwards) [u; group kick_to]
   */
  kick_back_height?: number;
  /**
   * peak, at the ball, of the penalty on too short a kick [u; group kick_to]
   */
  kick_short_height?: number;
  /**
   * the shortest useful kick (the short cone's reach) [m; group kick_to]
   */
  kick_short_radius_m?: number;
  /**
   * peak of every other robot's region in the attack field [u; group attack]
   */
  attack_robot_height?: number;
  /**
   * radius of every other robot's region (keeps apart) [m; group attack]
   */
  attack_robot_radius_m?: number;
  /**
   * height of the field-position mask outside a role's zone [u; group attack]
   */
  position_mask_height?: number;
  /**
   * distance outside the zone at which the mask is full [m; group attack]
   */
  position_mask_falloff_m?: number;
  /**
   * plateau on cells occluded from the ball by another robot [u; group attack]
   */
  clear_path_height?: number;
  /**
   * radius within which a robot blocks the line to ball [m; group attack]
   */
  clear_path_radius_m?: number;
  /**
   * distance-from-robot dish (per m squared), attack [u/m^2; group attack]
   */
  attack_dish_per_m2?: number;
  /**
   * peak of an opponent's (attractive) region in defence [u; group defend]
   */
  defend_opponent_height?: number;
  /**
   * radius of an opponent's region in defence [m; group defend]
   */
  defend_opponent_radius_m?: number;
  /**
   * depth of each other home robot's large negative region [u; group defend]
   */
  defend_home_height?: number;
  /**
   * radius of each other home robot's negative region [m; group defend]
   */
  defend_home_radius_m?: number;
  /**
   * negative distance-from-robot dish (per m squared) [u/m^2; group defend]
   */
  defend_dish_per_m2?: number;
  /**
   * how far in front of the marked point, towards goal [m; group defend]
   */
  mark_distance_m?: number;
  /**
   * we take control when this much nearer than them [m; group control]
   */
  control_gain_margin_m?: number;
  /**
   * we lose control when this much farther than them [m; group control]
   */
  control_lose_margin_m?: number;
  /**
   * a new kicker must be this much nearer the ball [m; group control]
   */
  kicker_hysteresis_m?: number;
  /**
   * no two targets nearer than this (a robot's width) [m; group team]
   */
  target_spacing_m?: number;
  /**
   * 1: failed robots leave the fields and roles are reassigned; 0: off [no unit; group team]
   */
  reallocation?: number;
  /**
   * a robot keeps its role unless a swap saves this much [m; group team]
   */
  role_hysteresis_m?: number;
  /**
   * added to a suspect, locked or ineffective robot's kick claim [m; group team]
   */
  kicker_penalty_m?: number;
  /**
   * how far in front of its goal line the goalie stands [m; group goalie]
   */
  goalie_depth_m?: number;
  /**
   * depth of the goal area where the goalie clears [m; group goalie]
   */
  goal_area_depth_m?: number;
  /**
   * half width of the goal area where the goalie clears [m; group goalie]
   */
  goal_area_half_width_m?: number;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "PresetSaved".
 */
export interface PresetSaved {
  saved: string;
  params: {
    [k: string]: number;
  };
  presets: string[];
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Presets".
 */
export interface Presets {
  presets: string[];
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "RecordingsOut".
 */
export interface RecordingsOut {
  recordings: RecordingOut[];
  recording: boolean;
  current: string | null;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "RecordingOut".
 */
export interface RecordingOut {
  name: string;
  start_ns: number | null;
  end_ns: number | null;
  duration_s: number;
  size_bytes: number;
  finished: boolean;
  status: "finished" | "recovered" | "unfinished" | "damaged";
  reason: string | null;
  started_utc: string | null;
  version: string | null;
  current: boolean;
  score: Score;
  events: number;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Score".
 */
export interface Score {
  for: number;
  against: number;
}
/**
 * The first message of ``/ws/replay``: the live hello, and the recording's span.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "ReplayHello".
 */
export interface ReplayHello {
  type: "hello";
  protocol: number;
  field: FieldInfo;
  params: ParamSpecOut[];
  fields: FieldCatalogue;
  frame_format: string;
  replay: ReplayStatus;
}
/**
 * Server to client on ``/ws/replay`` (text): where the cursor is and how it moves; the
 * answer to every op.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "ReplayStatus".
 */
export interface ReplayStatus {
  type: "replay";
  t_ns: number;
  start_ns: number;
  end_ns: number;
  playing: boolean;
  speed: number;
  skip_stopped: boolean;
  ended: boolean;
  name: string | null;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "ResetIn".
 */
export interface ResetIn {
  /**
   * None: the same seed again
   */
  seed?: number | null;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "SamplesIn".
 */
export interface SamplesIn {
  class_name: string;
  /**
   * @minItems 5
   * @maxItems 20000
   */
  bgr: [
    [number, number, number],
    [number, number, number],
    [number, number, number],
    [number, number, number],
    [number, number, number],
    ...[number, number, number][]
  ];
  apply?: boolean;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "SamplesOut".
 */
export interface SamplesOut {
  class_name: string;
  samples: number;
  applied: boolean;
  colour_profile: {
    [k: string]: unknown;
  };
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "SaveIn".
 */
export interface SaveIn {
  name: string;
}
/**
 * What the replay plots show, a row per tick (thinned evenly to at most 2000 rows).
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "SeriesOut".
 */
export interface SeriesOut {
  columns: string[];
  rows: (number | string | null)[][];
  every: number;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Session".
 */
export interface Session {
  ok: boolean;
}
/**
 * The latest loop tick: what vision saw, what MAPS planned, how long each stage took.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "State".
 */
export interface State {
  seq: number;
  t_ns: number;
  state: string;
  coordination: boolean;
  sent: boolean;
  world: StateWorld;
  plan: PlanSnapshot | null;
  timings: {
    [k: string]: StageTiming;
  };
  loop_hz: number;
  radio: RadioStats;
  vision: VisionHealth;
  sim: SimState | null;
  events: Event[];
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "StateWorld".
 */
export interface StateWorld {
  field: FieldInfo;
  ball: Point | null;
  home: HomeSnapshot[];
  opponents: Point[];
  t_ns: number;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "StageTiming".
 */
export interface StageTiming {
  last_us: number;
  p50_us: number;
  p99_us: number;
}
/**
 * One look at a link: what went on the wire and what went wrong.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "RadioStats".
 */
export interface RadioStats {
  port: string;
  link_up: boolean;
  frames_sent: number;
  bytes_sent: number;
  halt_frames_sent: number;
  frames_per_s: number;
  bytes_per_s: number;
  dropped_stale: number;
  write_errors: number;
  bad_plans: number;
  reconnects: number;
  last_error: string | null;
  stalled?: boolean;
  write_timeouts?: number;
}
/**
 * Server to client (text): a message the server could not take; the stream goes on.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "StreamError".
 */
export interface StreamError {
  type: "error";
  message: string;
}
/**
 * Server to client (text): the answer to a ``subscribe``.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "Subscribed".
 */
export interface Subscribed {
  type: "subscribed";
  fields: string[];
  rejected: {
    [k: string]: string;
  };
}
/**
 * ``POST /api/tune``: a tune on the console's machine, with ``maps-console tune``'s options.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "TuneIn".
 */
export interface TuneIn {
  params?: string | null;
  budget?: number;
  sessions_per_trial?: number;
  minutes?: number;
  /**
   * @minItems 1
   */
  opponents?: [
    "stationary" | "stationary-wall" | "stationary-spread" | "none" | "chaser",
    ...("stationary" | "stationary-wall" | "stationary-spread" | "none" | "chaser")[]
  ];
  objective?: "goal-diff" | "goals-for" | "goals-against" | "result";
  profile?: "modern" | "rr98";
  sampler?: "tpe" | "random";
  seed?: number;
  holdout?: number;
  top?: number;
  workers?: number | null;
  window?: number | null;
  preset?: string;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "TuneStatus".
 */
export interface TuneStatus {
  state: "idle" | "running" | "done" | "stopped" | "failed";
  phase: ("search" | "holdout") | null;
  budget: number | null;
  done: number;
  objective: ("goal-diff" | "goals-for" | "goals-against" | "result") | null;
  profile: ("modern" | "rr98") | null;
  holdout_seeds: number[];
  top: number | null;
  trials: TuneTrial[];
  defaults: TuneDefaults | null;
  holdout: TuneHeldOut[];
  best: TuneBest | null;
  preset: string | null;
  error: string | null;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "TuneTrial".
 */
export interface TuneTrial {
  trial: number;
  state: "complete" | "failed";
  objective: number | null;
  params: {
    [k: string]: number;
  };
  per_opponent: {
    [k: string]: number;
  } | null;
  error: string | null;
  attempts: number;
}
/**
 * The planner's defaults on the same training and held-out sessions.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "TuneDefaults".
 */
export interface TuneDefaults {
  objective: number | null;
  holdout_objective: number | null;
  holdout_ci: TuneInterval | null;
  per_opponent: {
    [k: string]: number;
  } | null;
}
/**
 * One weight set's held-out score: the mean per-session score and its 95 % interval.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "TuneInterval".
 */
export interface TuneInterval {
  mean: number;
  ci_low: number | null;
  ci_high: number | null;
  sessions: number;
}
/**
 * One of the best trials, re-scored on the held-out seeds.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "TuneHeldOut".
 */
export interface TuneHeldOut {
  trial: number;
  train_objective: number;
  objective: number | null;
  holdout_ci: TuneInterval | null;
  per_opponent: {
    [k: string]: number;
  } | null;
  vs_defaults: TuneVsDefaults | null;
  error: string | null;
}
/**
 * A re-scored trial minus the defaults, session by session on the same held-out sessions.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "TuneVsDefaults".
 */
export interface TuneVsDefaults {
  diff: number;
  se: number;
  z: number;
  ci_low: number | null;
  ci_high: number | null;
  sessions: number;
  beats: boolean;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "TuneBest".
 */
export interface TuneBest {
  trial: number;
  objective: number;
  train_objective: number;
  params: {
    [k: string]: number;
  };
  holdout_ci: TuneInterval | null;
  per_opponent: {
    [k: string]: number;
  } | null;
  vs_defaults: TuneVsDefaults;
}
/**
 * One moment (``t_ns``), a range (``from_ns``, ``to_ns``) or, with neither, the whole
 * recording, re-planned with ``params`` on top of the weights in force at each tick.
 *
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "WhatIfIn".
 */
export interface WhatIfIn {
  t_ns?: number | null;
  from_ns?: number | null;
  to_ns?: number | null;
  params?: {
    [k: string]: number;
  };
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "WhatIfOut".
 */
export interface WhatIfOut {
  frames: WhatIfFrame[];
  frames_planned: number;
  frames_changed: number;
  changed_fraction: number;
  per_robot: {
    [k: string]: RobotChanges;
  };
  truncated: boolean;
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "WhatIfFrame".
 */
export interface WhatIfFrame {
  t_ns: number;
  seq: number;
  recorded: PlanSnapshot;
  replanned: PlanSnapshot;
  changed: boolean;
  changed_robots: number[];
}
/**
 * This interface was referenced by `Wire`'s JSON-Schema
 * via the `definition` "RobotChanges".
 */
export interface RobotChanges {
  planned: number;
  changed: number;
  changed_fraction: number;
}
