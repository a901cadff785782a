#include "lbdem/sim/Config.hpp"

namespace lbdem {

namespace {

CouplingSetup readCoupling(const Scene& scene, const FluidSetup& fluid) {
    CouplingSetup s;
    const SceneTable c = scene["coupling"];
    s.hydraulicRatio = c.number("hydraulic_radius");
    s.remapTolerance = c.number("remap_tolerance");
    s.refill = c.choice("refill");
    s.fillAhead = c.boolean("fill_ahead");
    for (const SceneTable& r : c.tableArray("ring"))
        s.rings.push_back({r.number("x"), r.number("y"), r.number("r")});
    // periodic x: the lattice wraps, the particles do not; the run stops one whose particles come
    // within the ghost range of x = 0 or x = L
    s.periodicParticles = fluid.boundaries.periodicX();
    return s;
}

CheckpointSetup readCheckpoint(const Scene& scene) {
    CheckpointSetup s;
    const SceneTable c = scene["checkpoint"];
    s.everySteps = c.integer("every_steps");
    s.everyMinutes = c.number("every_minutes");
    s.keep = static_cast<int>(c.integer("keep"));
    s.atEnd = c.boolean("at_end");
    return s;
}

WatchdogSetup readWatchdog(const Scene& scene, const FluidSetup& fluid) {
    WatchdogSetup s;
    const SceneTable w = scene["watchdog"];
    s.everySteps = w.integer("every_steps");
    s.maxMach = w.number("max_mach");
    s.maxOverlap = w.number("max_overlap");
    s.maxMassDrift = w.number("max_mass_drift");
    for (const auto& side : fluid.boundaries.sides)
        for (const auto& seg : side)
            if (seg.kind == BoundaryKind::Velocity || seg.kind == BoundaryKind::Pressure)
                s.closedDomain = false;
    return s;
}

BalanceSetup readBalance(const Scene& scene) {
    BalanceSetup s;
    const SceneTable b = scene["balance"];
    s.everySteps = b.integer("every_steps");
    s.threshold = b.number("threshold");
    return s;
}

DecompositionSetup readDecomposition(const Scene& scene) {
    DecompositionSetup s;
    const SceneTable d = scene["decomposition"];
    s.kind = d.choice("kind");
    s.block = static_cast<int>(d.integer("block"));
    if (s.block == 1)
        d.fail("block", "= 1 (allowed: 0, the default, chosen by lbdem, or [2, 1048576] cells)");
    // a grain's work per lattice step (its map, links and DEM sub-steps) in cell updates: about 450
    // in the small jet scene here (docs/scaling.md); blocks are weighted by cells and grains
    s.grainCost = d.number("grain_cost");
    return s;
}

} // namespace

Config readConfig(const Scene& scene) {
    Config c;
    c.sceneName = scene.name();
    c.fluid = readFluidSetup(scene, false); // [run] and [output] once the step is known
    c.dem = readDemSetup(scene, c.fluid.length, c.fluid.height, c.fluid.fluid ? c.fluid.density : 0.0);
    if (!c.fluid.fluid && !c.dem.enabled)
        throw SceneError(scene.name() +
                         ": the scene has neither a [fluid] nor a [particles] section: nothing to run");
    c.coupled = c.fluid.fluid && c.dem.enabled;
    if (c.coupled) c.coupling = readCoupling(scene, c.fluid);
    c.time = resolveTimeSteps(scene, c.fluid, c.dem); // every time step, once
    readRunSetup(scene, c.fluid);
    c.checkpoint = readCheckpoint(scene);
    c.watchdog = readWatchdog(scene, c.fluid);
    c.balance = readBalance(scene);
    c.decomposition = readDecomposition(scene);
    scene.checkAllKeysUsed();
    c.resolvedScene = scene.resolvedJson(2);
    return c;
}

} // namespace lbdem
