// Minimal C++ host of capsule-lbm: the C ABI behind a small RAII class that throws on error.
//
// Build (after `cargo build --release`):
//   g++ -std=c++11 -Iinclude examples/cpp/minimal.cpp -Ltarget/release -lcapsule_lbm
//       -Wl,-rpath,$PWD/target/release -o minimal_cpp
// Usage: minimal_cpp [SCENE_JSON [T_END [DT]]]  (prints CSV: time,D_xz,inclination,area,volume)
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>

#include "capsule_lbm.h"

class Simulation {
  public:
    explicit Simulation(const std::string &scene_json) {
        char err[512];
        CapsuleSim *raw = nullptr;
        if (capsule_init(scene_json.c_str(), &raw, err, sizeof err) != CAPSULE_STATUS_OK)
            throw std::runtime_error(err);
        sim_.reset(raw);
    }
    void step(double dt) { check(capsule_do_step(sim_.get(), dt)); }
    double get(int32_t (*getter)(const CapsuleSim *, double *)) const {
        double x = 0.0;
        check(getter(sim_.get(), &x));
        return x;
    }
    void velocity(const double xyz[3], double u[3]) const {
        check(capsule_sample_velocity(sim_.get(), xyz, u));
    }

  private:
    void check(int32_t status) const {
        if (status != CAPSULE_STATUS_OK)
            throw std::runtime_error(std::string(capsule_status_str(status)) + ": " +
                                     capsule_last_error(sim_.get()));
    }
    std::unique_ptr<CapsuleSim, void (*)(CapsuleSim *)> sim_{nullptr, capsule_free};
};

int main(int argc, char **argv) {
    std::string scene = argc > 1 ? argv[1]
                                 : R"({"scene":"shear","radius":4,"domain":[24,16,24],"G":0.1,)"
                                   R"("Re":0.1,"nu":0.1,"mesh_level":2,"threads":2})";
    double t_end = argc > 2 ? std::atof(argv[2]) : 0.5;
    double dt = argc > 3 ? std::atof(argv[3]) : 0.1;
    try {
        Simulation sim(scene);
        std::printf("time,D_xz,inclination,area,volume\n");
        for (int k = 1; k <= int(t_end / dt + 0.5); k++) {
            sim.step(dt);
            std::printf("%.17g,%.17g,%.17g,%.17g,%.17g\n", sim.get(capsule_get_time),
                        sim.get(capsule_get_dxz), sim.get(capsule_get_inclination),
                        sim.get(capsule_get_area), sim.get(capsule_get_volume));
        }
        const double centre[3] = {12.0, 8.0, 20.0};
        double u[3];
        sim.velocity(centre, u);
        std::fprintf(stderr, "u(12, 8, 20) = (%g, %g, %g)\n", u[0], u[1], u[2]);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "capsule-lbm: %s\n", e.what());
        return 1;
    }
    return 0;
}
