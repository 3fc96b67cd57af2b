// The wire protocol between the OpenFOAM adapter (fluid side, MPMD app 0) and the engine (app 1).
//
// Plain MPI + std::vector, no OpenFOAM and no engine types: both programs link this one library, so the
// message layout is written down once. Every exchange is a *phase* in which every rank of each side sends
// exactly one message to, and receives exactly one message from, every rank of the other side (non-blocking,
// polled with a timeout), so no rank can be served twice in a phase and no phase can deadlock.
//
//   start-up   hello (fluid leader -> engine leader), engine hello (engine leader -> fluid leader), the
//              boundary (fluid leader -> engine leader: the table of boundary patches; every fluid rank -> every
//              engine rank: the faces of its open patches, and with EngineHello::wall_faces the triangles of its
//              wall patches), then a regroup phase;
//   regroup    engine ranks -> all fluid ranks: their active boxes (one per body they hold); fluid ranks ->
//              engine ranks: the geometry (centre, volume, bounding box) of the cells overlapping any of
//              that engine rank's boxes;
//   step       fluid -> engine: header + u of the listed cells (EngineHello::solid_force = 1: the reaction
//              velocity u_r of tfsiCoupling, whose (32) gives minus the direct forcing); engine -> fluid:
//              header + for the same cells the numerators of B (37) applied to B'(1) and B'(v) of the rank's own particles,
//              and the denominator sum_j w_ij of its pMesh; the fluid adds the numerators of all engine
//              ranks and divides by the largest denominator (a rank whose cells do not surround cell i
//              sees fewer pMesh voxels there, never more);
//              With EngineHello::static_solid the engine answers only the first step (the fields never change).
//              An answer with StepHeader::stop_request asks the fluid to end the run after its next step
//              (run.stop_when: bodies_left).
//   remesh     a header whose command is Command::remesh, when the fluid's mesh has changed (adaptive refinement):
//              a regroup phase on the new cells follows, and the engine answers with the solid fields (as a step
//              answer) of its particles as they are, on the new cells; the fluid's next message is its step's.
//   stop       a step whose fluid header says Command::stop; the engine answers, then both disconnect.
//
// A side that fails aborts the whole job with MPI_Abort after printing its reason (mpirun then ends every
// rank of both programs); a side that waits longer than the timeout for the other aborts likewise.
#pragma once

#include <mpi.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tfsi::coupling {

constexpr int protocol_version = 6;
constexpr int fluid_app = 0;   // MPI_APPNUM of the fluid program (launched first)
constexpr int engine_app = 1;  // MPI_APPNUM of the engine

// Doubles per cell in each message body.
constexpr int geometry_stride = 10;  // centre(3) volume(1) bbox min(3) bbox max(3)
constexpr int velocity_stride = 3;   // u_f(3)
constexpr int solid_stride = 5;      // sum_j alpha_j w_ij, sum_j (alpha u_s)_j w_ij (3), sum_j w_ij
constexpr int header_size = 15;      // doubles at the head of every step message
constexpr int face_stride = 8;       // boundary face: patch index, centre(3), unit outward normal(3), radius
constexpr int triangle_stride = 10;  // wall triangle: patch index, three corners (9)

// Values of the refinement field (FluidEndpoint::mark_exchanged).
constexpr double refine_exchanged = 1.0;
constexpr double refine_keep = 0.5;

// remesh (fluid -> engine, header only): the fluid's mesh changed (adaptive refinement); the regroup phase on the new
// cells follows at once, then the engine's answer of solid fields on them.
enum class Command : int { step = 1, stop = 2, remesh = 3 };

// The sharpening g(alpha) of eq. (58) the forcing uses (cell_fields.hpp).
enum class Sharpening : std::int32_t { none = 0, power = 1, tanh = 2 };
// coupling.solid_force: what the fluid sends for the engine's force (32): slip = the cell velocity u,
// reaction = the velocity u_r whose (32) is minus the direct forcing (cell_fields.hpp, reaction_velocity).
enum class SolidForce : std::int32_t { slip = 0, reaction = 1 };
// A boundary patch of the fluid mesh: a wall, or an opening (inlet, outlet: any patch that is neither a wall nor
// a constraint such as empty, symmetry, wedge, cyclic or processor).
enum class PatchKind : std::int32_t { wall = 0, open = 1 };

// One row of the patch table (fluid leader -> engine leader at start-up).
struct PatchRecord {
  char name[128] = {};
  PatchKind kind = PatchKind::wall;
  std::int32_t reserved = 0;
};

// Fluid leader -> engine leader at start-up (fixed-size, sent as bytes).
struct FluidHello {
  std::int32_t version = protocol_version;
  std::int32_t n_fluid_ranks = 0;
  double start_time = 0;
  double end_time = 0;
  double dt = 0;
  double write_interval = -1;  // seconds between OpenFOAM writes, or -1 if not time-based
  char case_dir[1024] = {};
};

// Engine leader -> fluid leader at start-up.
struct EngineHello {
  std::int32_t version = protocol_version;
  std::int32_t n_engine_ranks = 0;
  Sharpening sharpening = Sharpening::none;
  SolidForce solid_force = SolidForce::slip;
  // 1: every body is static, so the solid fields of the first step hold for the whole run: after the first
  // step the engine answers no step message (the fluid sends u for the diagnostics and goes on, never waiting
  // for the engine), only the stop. 0: the engine answers every step.
  std::int32_t static_solid = 0;
  // 1: a wall is made of mesh patches (walls[].patches): the fluid also sends the triangles of every wall patch.
  std::int32_t wall_faces = 0;
  double sharpening_parameter = 1;  // exponent m (power) or width l_w (tanh), eq. (58)
  double sharpening_threshold = 0.5;  // alpha_t (tanh), eq. (58)
  double timeout_s = 600;
  // The cap g_max of the forcing weight in (35) unless the fvOption sets its own gMax: 1 - 1e-6 with the slip
  // force (the solid holds the fluid to ~1e-6 of the slip), 0.9 with the reaction force, where a higher cap
  // makes the interior pressure of a deforming body a growing mode.
  double g_max = 1 - 1e-6;
  char run_name[256] = {};
};

// Header of every step message, both directions (header_size doubles).
struct StepHeader {
  double command = static_cast<double>(Command::step);  // fluid -> engine
  double time_index = 0;                               // OpenFOAM time index of the fluid state sent
  double time = 0;                                     // time of the fluid state sent
  double dt = 0;                                       // the step about to be taken
  double regroup = 0;                                  // engine -> fluid: 1 = redo the regroup phase next
  double n_cells = 0;                                  // cells in the body of this message
  double solid_slip = 0;   // fluid -> engine: max |u - u_s| over cells with alpha_s >= 0.999 (all fluid ranks)
  double solid_cells = 0;  // fluid -> engine: number of such cells
  // fluid -> engine, about the step just solved (all fluid ranks), per unit fluid density (the engine
  // multiplies by rho): the force the direct forcing applied to the fluid, sum_i f_i V_i, and its power
  // sum_i u_i . f_i V_i, eq. (A9).
  double fluid_force[3] = {0, 0, 0};
  double fluid_power = 0;
  // fluid -> engine: 1 when OpenFOAM has just written this time (its fields on disk), so the engine's
  // checkpoint of the same instant makes a restart point of the coupled job.
  double write_time = 0;
  // engine -> fluid: 1 = end the run after the next step (every deformable body has left the domain).
  double stop_request = 0;
  // fluid -> engine: the solid volume the forcing saw, sum_i alpha_s,i V_i over every fluid cell (B o B'(1),
  // all fluid ranks): it equals the particles' volume on the pMesh, also across a refinement of the mesh.
  double solid_volume = 0;
  std::array<double, header_size> pack() const;
  static StepHeader unpack(const double* p);
};

// MPI_COMM_WORLD split by MPI_APPNUM (collective over the real world; each program calls it once).
MPI_Comm split_app_world();

// Intercommunicator between the fluid and engine app communicators (collective over the real world).
MPI_Comm connect(MPI_Comm app_comm, int my_app);

// How wait_all waits, chosen by connect() for the whole job: spin (yielding the core to any other runnable
// work) while the job's ranks on a node do not outnumber its cores, else back off with sleeps of at most
// cap_us. TFSI_WAIT_SLEEP_CAP_US in the environment overrides it: 0 spins, N > 0 sleeps up to N us.
struct WaitPolicy {
  long cap_us = 1000;       // the longest sleep; 0: spin
  std::string description;  // for the engine's start-up line
  bool spin() const { return cap_us == 0; }
};
WaitPolicy choose_wait_policy(int ranks_on_node, int cores_on_node, const char* cap_env);
const WaitPolicy& wait_policy();

// Polls outstanding requests until all complete; after timeout_s prints `what` and aborts the job.
void wait_all(std::vector<MPI_Request>& requests, double timeout_s, const std::string& what);

// One phase, sending side: sends[p] goes to remote rank p (every remote rank gets exactly one message).
void send_all(MPI_Comm inter, const std::vector<std::vector<double>>& sends, int tag, double timeout_s,
              const std::string& what);
// The same without waiting: the sends are posted and their requests returned; `sends` must stay alive and
// unchanged until wait_all on the requests (a fluid that does not wait for the engine's answer).
std::vector<MPI_Request> post_all(MPI_Comm inter, const std::vector<std::vector<double>>& sends, int tag);
// One phase, receiving side: recvs[p] (pre-sized to the expected length) from every remote rank p.
void recv_all(MPI_Comm inter, std::vector<std::vector<double>>& recvs, int tag, double timeout_s,
              const std::string& what);
// The same with lengths unknown to the receiver: the lengths travel first.
void send_all_sized(MPI_Comm inter, const std::vector<std::vector<double>>& sends, int tag,
                    double timeout_s, const std::string& what);
void recv_all_sized(MPI_Comm inter, std::vector<std::vector<double>>& recvs, int tag, double timeout_s,
                    const std::string& what);

// Leader-to-leader fixed-size message, then broadcast inside the receiving side's app communicator.
void send_to_remote_leader(MPI_Comm inter, MPI_Comm app, const void* data, int bytes, int tag,
                           double timeout_s, const std::string& what);
void recv_from_remote_leader(MPI_Comm inter, MPI_Comm app, void* data, int bytes, int tag,
                             double timeout_s, const std::string& what);

// Print "[side] message" on stderr and end the whole job (both programs) with `code`.
[[noreturn]] void abort_job(const std::string& side, const std::string& message, int code);

// Message tags.
enum Tag : int { tag_hello = 101, tag_engine_hello = 102, tag_boxes = 103, tag_geometry = 104,
                 tag_velocity = 105, tag_solid = 106, tag_patches = 107, tag_faces = 108, tag_wall_faces = 109 };

}  // namespace tfsi::coupling
