"""Small helpers shared by the coupled benchmarks: write an OpenFOAM case, run it through build/bin/tfsi,
read fields back. Plain Python (Debian's /usr/bin/python3 with numpy)."""
import os
import re
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
# The readers of a run's cost (the engine's cost line, its rank counts, the PD sub-steps of the coupling CSV):
# the launcher's own, which `tfsi info --cores --from RUN_DIR` uses.
sys.path.insert(0, os.path.join(REPO, "engine", "launcher"))
from tfsi_split import engine_cost, engine_ranks, mean_substeps  # noqa: E402,F401
# Published reference data (benchmarks/reference/README.md names each file's source and grade).
REFERENCE = os.path.join(REPO, "benchmarks", "reference")
TFSI = os.environ.get("TFSI", os.path.join(REPO, "build", "bin", "tfsi"))

HEADER = "FoamFile { version 2.0; format ascii; class %s; object %s; }\n"


def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def rigid_config(name, dx, bodies, diagnostics="", extra=""):
    """The engine run config of a rigid-body benchmark (docs/config.md): plain progress output, rho 1000, power
    sharpening 1.2 (docs/forcing.md). bodies: the YAML list under `bodies:`, one item per line, indented by two
    spaces; diagnostics: the flow mapping's contents, or "" for none; extra: more top-level YAML lines (a
    `refinement:` or `coupling:` section)."""
    diag = f"diagnostics: {{{diagnostics}}}\n" if diagnostics else ""
    return f"""version: 1
run: {{name: {name}, output_dir: output, progress: plain}}
fluid: {{rho: 1000}}
particles: {{spacing: {dx}}}
forcing: {{sharpening: {{type: power, exponent: 1.2}}}}
{extra}{diag}bodies:
{bodies}"""


def refinement_yaml(levels, interval=1, buffer_layers=2, margin=None):
    """The run config lines of adaptive refinement (docs/refinement.md) with `levels` levels; margin (m): the
    coupling.active_margin, i.e. how far around the body the cells are refined (default 2 d_p)."""
    if levels <= 0:
        return ""
    text = f"refinement: {{levels: {levels}, interval: {interval}, buffer_layers: {buffer_layers}}}\n"
    if margin is not None:
        text += f"coupling: {{active_margin: {margin}}}\n"
    return text


def cells_over_time(csv_path):
    """(time, fluid cells) of a run's coupling CSV (the cell count changes with adaptive refinement)."""
    d = np.genfromtxt(csv_path, delimiter=",", names=True)
    d = d[d["dt"] > 0]
    return d["time"], d["fluid_cells"]


P_SOLVERS = {
    "pcg": "solver PCG; preconditioner DIC;",
    # Agglomerated algebraic multigrid: the same solution to the tolerance. Not faster here: on the 110,700-cell
    # D/50 cylinder its first 50 steps took 66 s against PCG's 50 s (1 core).
    "gamg": "solver GAMG; smoother GaussSeidel; nCellsInCoarsestLevel 50;",
}


def write_common(case, nu, with_decompose=True, p_solver="pcg", ddt="Euler"):
    """fvSchemes (time scheme `ddt`), fvSolution (PIMPLE), transport, laminar turbulence, the tfsi fvOption."""
    write(f"{case}/system/fvSchemes", HEADER % ("dictionary", "fvSchemes") + """
ddtSchemes { default %s; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linear; div((nuEff*dev2(T(grad(U))))) Gauss linear; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
""" % ddt)
    write(f"{case}/system/fvSolution", HEADER % ("dictionary", "fvSolution") + """
solvers
{
    p { %s tolerance 1e-9; relTol 0.01; }
    pFinal { $p; relTol 0; }
    "(U|UFinal)" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-10; relTol 0; }
}
PIMPLE { momentumPredictor yes; nOuterCorrectors 1; nCorrectors 2; nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }
""" % P_SOLVERS[p_solver])
    if with_decompose:
        write(f"{case}/system/decomposeParDict", HEADER % ("dictionary", "decomposeParDict") +
              "numberOfSubdomains 2; method simple; coeffs { n (2 1 1); }\n")
    write(f"{case}/constant/transportProperties", HEADER % ("dictionary", "transportProperties") +
          f"transportModel Newtonian; nu {nu};\n")
    write(f"{case}/constant/turbulenceProperties", HEADER % ("dictionary", "turbulenceProperties") +
          "simulationType laminar;\n")
    write(f"{case}/constant/fvOptions", HEADER % ("dictionary", "fvOptions") +
          'tfsiForcing { type tfsiDirectForcing; libs ("libtfsiFoamAdapter.so"); fields (U); }\n')


def write_flow_rate_fields(case, table):
    """0/U and 0/p of a vessel with patches inlet, outlet and wall: the inlet's volumetric flow rate from `table`,
    (t [s], phi [m^3/s]) points (OpenFOAM's flowRateInletVelocity), p = 0 at the outlet, no-slip wall."""
    rows = " ".join(f"({t:.6g} {q:.8g})" for t, q in table)
    write(f"{case}/0/U", HEADER % ("volVectorField", "U") + f"""
dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);
boundaryField
{{
    inlet {{ type flowRateInletVelocity; volumetricFlowRate table ( {rows} ); value uniform (0 0 0); }}
    outlet {{ type inletOutlet; inletValue uniform (0 0 0); value uniform (0 0 0); }}
    wall {{ type noSlip; }}
}}
""")
    write(f"{case}/0/p", HEADER % ("volScalarField", "p") + """
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { inlet { type zeroGradient; } outlet { type fixedValue; value uniform 0; } wall { type zeroGradient; } }
""")


def control_dict(case, t_end, dt, write_control, write_interval, extra_functions=""):
    """extra_functions: more function-object entries after tfsi (OpenFOAM dictionary text)."""
    write(f"{case}/system/controlDict", HEADER % ("dictionary", "controlDict") + f"""
application pimpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime {t_end};
deltaT {dt}; writeControl {write_control}; writeInterval {write_interval}; purgeWrite 0; writeFormat ascii;
writePrecision 12; timeFormat general; timePrecision 10; runTimeModifiable false;
libs ("libtfsiFoamAdapter.so");
functions {{ tfsi {{ type tfsiCoupling; libs ("libtfsiFoamAdapter.so"); }} {extra_functions}}}
""")


def run_foam(case, *args):
    """Runs one OpenFOAM utility or solver on `case` (WM_PROJECT_DIR set for Debian's OpenFOAM), appends its
    output to case/log.<tool> and returns its stdout; exits with the output's tail on failure."""
    env = dict(os.environ, WM_PROJECT_DIR=os.environ.get("WM_PROJECT_DIR", "/usr/share/openfoam"))
    p = subprocess.run(list(args) + ["-case", case], capture_output=True, text=True, env=env)
    log = os.path.join(case, f"log.{args[0]}")
    with open(log, "a") as f:
        f.write(p.stdout + p.stderr)
    if p.returncode != 0:
        raise SystemExit(f"{args[0]} failed in {case} (log: {log}):\n{p.stdout[-1500:]}{p.stderr[-1500:]}")
    return p.stdout


def run_tfsi(case, config, run_dir, np_fluid=1, np_engine=1, live=False):
    """Runs the coupled job; returns wall seconds. Exits with the job's log tail on failure. live: show the
    launcher's progress lines as they come instead of capturing them."""
    t0 = time.time()
    cmd = [TFSI, "run", "-n", str(np_fluid), "-m", str(np_engine), "-o", run_dir, "--force", case, config]
    if live:
        p = subprocess.run(cmd)
        if p.returncode != 0:
            raise SystemExit(f"{run_dir}: the coupled job failed ({p.returncode}); log: {run_dir}/log.tfsi")
        return time.time() - t0
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"{run_dir}: the coupled job failed ({p.returncode}):\n{p.stderr[-2000:]}")
    return time.time() - t0


def read_vectors(path):
    """internalField of an ASCII volVectorField (nonuniform List<vector>)."""
    text = open(path).read()
    m = re.search(r"internalField\s+nonuniform\s+List<vector>\s*(\d+)\s*\(", text)
    n = int(m.group(1))
    vals = re.findall(r"\(([^()]*)\)", text[m.end():])[:n]
    return np.array([[float(x) for x in v.split()] for v in vals])


def bilinear(f, xc, yc, x, y):
    """Bilinear interpolation of cell-centre data f[j, i] on the uniform centres xc, yc at points (x, y)."""
    dx, dy = xc[1] - xc[0], yc[1] - yc[0]
    i = np.clip(np.searchsorted(xc, x) - 1, 0, len(xc) - 2)
    j = np.clip(np.searchsorted(yc, y) - 1, 0, len(yc) - 2)
    tx = (x - xc[i]) / dx
    ty = (y - yc[j]) / dy
    return ((1 - tx) * (1 - ty) * f[j, i] + tx * (1 - ty) * f[j, i + 1] +
            (1 - tx) * ty * f[j + 1, i] + tx * ty * f[j + 1, i + 1])


def blockmesh_grid(case, xs, ys, nx, ny, gx, gy, depth, patches, first=None):
    """blockMeshDict of a grid of (len(xs) - 1) x (len(ys) - 1) blocks on the x lines xs and the y lines ys, one
    cell of `depth` in z (2D: front and back are empty). nx, ny, gx, gy: cells and simpleGrading of each block
    column / row. patches: {name: (type, [sides])}, sides among left, right, bottom, top. first = (i, j) lists
    that block first, so its cells are numbered 0 .. nx[i] ny[j] - 1, x fastest."""
    bx, by = len(xs) - 1, len(ys) - 1
    vid = lambda i, j, k: (bx + 1) * (by + 1) * k + (bx + 1) * j + i  # noqa: E731
    verts = " ".join(f"({xs[i]} {ys[j]} {z})" for z in (0.0, depth) for j in range(by + 1) for i in range(bx + 1))

    def block(i, j):
        return (f"hex ({vid(i,j,0)} {vid(i+1,j,0)} {vid(i+1,j+1,0)} {vid(i,j+1,0)} {vid(i,j,1)} {vid(i+1,j,1)} "
                f"{vid(i+1,j+1,1)} {vid(i,j+1,1)}) ({nx[i]} {ny[j]} 1) simpleGrading ({gx[i]} {gy[j]} 1)")
    order = [(i, j) for j in range(by) for i in range(bx)]
    if first is not None:
        order = [tuple(first)] + [b for b in order if b != tuple(first)]
    sides = {
        "bottom": [f"({vid(i,0,0)} {vid(i+1,0,0)} {vid(i+1,0,1)} {vid(i,0,1)})" for i in range(bx)],
        "top": [f"({vid(i,by,0)} {vid(i,by,1)} {vid(i+1,by,1)} {vid(i+1,by,0)})" for i in range(bx)],
        "left": [f"({vid(0,j,0)} {vid(0,j,1)} {vid(0,j+1,1)} {vid(0,j+1,0)})" for j in range(by)],
        "right": [f"({vid(bx,j,0)} {vid(bx,j+1,0)} {vid(bx,j+1,1)} {vid(bx,j,1)})" for j in range(by)],
    }
    fb = []
    for (i, j) in order:
        fb.append(f"({vid(i,j,0)} {vid(i,j+1,0)} {vid(i+1,j+1,0)} {vid(i+1,j,0)})")
        fb.append(f"({vid(i,j,1)} {vid(i+1,j,1)} {vid(i+1,j+1,1)} {vid(i,j+1,1)})")
    boundary = "".join(f"    {name} {{ type {kind}; faces ( {' '.join(f for s in ss for f in sides[s])} ); }}\n"
                       for name, (kind, ss) in patches.items())
    write(f"{case}/system/blockMeshDict", HEADER % ("dictionary", "blockMeshDict") + f"""
vertices ( {verts} );
blocks ( {' '.join(block(i, j) for i, j in order)} );
boundary
(
{boundary}    frontAndBack {{ type empty; faces ( {' '.join(fb)} ); }}
);
""")


def blockmesh_3x3(case, xs, ys, nx, ny, gx, gy, depth, patches, core_first=False):
    """blockmesh_grid of 3 x 3 blocks (4 lines each way); core_first lists the centre block first."""
    blockmesh_grid(case, xs, ys, nx, ny, gx, gy, depth, patches, (1, 1) if core_first else None)
