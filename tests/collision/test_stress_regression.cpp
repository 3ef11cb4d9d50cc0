// Regression tests for the pop-throughs `tangible-bench stress` found (seed 1): the recorded
// HIPs of each offending tick and the ticks before it, from the last tick in free space, fed
// to the default response (the god-object) on the same mesh and judged every tick by the
// independent oracle, by both of its rules.
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "collision_fixtures.h"
#include "tangible/io/mesh_file.h"
#include "tangible/sample/make_sample.h"

namespace tangible {
namespace {

constexpr const char* kMonstree = "monstree/surface-L3-clean.ply";

struct StressMesh {
  HapticModel model;
  std::unique_ptr<PopThroughOracle> oracle;
};

// The stress benchmark's sample: make_sample_scene (300,000 triangles), default prep.
StressMesh make_sample_mesh(std::uint64_t seed) {
  StressMesh s;
  SampleOptions o;
  o.triangles = 300'000;
  o.seed = seed;
  s.model = preprocess(make_sample_scene(o).mesh, PrepOptions{});
  s.oracle = std::make_unique<PopThroughOracle>(s.model.mesh);
  return s;
}

// The stress benchmark's sample of seed 1 (its default).
const StressMesh& sample_mesh() {
  static const StressMesh mesh = make_sample_mesh(1);
  return mesh;
}

const StressMesh& monstree_mesh() {
  static const StressMesh mesh = [] {
    StressMesh s;
    Expected<TriangleMesh> raw = read_mesh((test::shared_data() / kMonstree).string());
    if (!raw) return s;
    s.model = preprocess(*raw, PrepOptions{});
    s.oracle = std::make_unique<PopThroughOracle>(s.model.mesh);
    return s;
  }();
  return mesh;
}

// The first HIP resets the detector (free space there); the oracle judges every later tick.
std::string first_pop_through(const StressMesh& s, const std::vector<Vec3f>& hips) {
  ContactDetector detector(s.model.mesh, s.model.grid);
  detector.reset(hips.front());
  Vec3f last_proxy = hips.front();
  for (std::size_t i = 1; i < hips.size(); ++i) {
    const ContactReport r = detector.detect(hips[i]);
    PopThroughCheck c = s.oracle->check(last_proxy, hips[i], r.contact, r.proxy);
    if (c.verdict == PopThrough::kNone) c = s.oracle->check_path(last_proxy, hips[i], r.contact, r.proxy);
    if (c.verdict != PopThrough::kNone) {
      std::ostringstream out;
      out << "tick " << i << " of " << hips.size() - 1 << ": " << to_string(c.verdict) << " (face " << c.face
          << "), path " << to_string(r.path) << ", primitive " << to_string(r.primitive.kind) << " " << r.primitive.id;
      return out.str();
    }
    last_proxy = r.proxy;
  }
  return "";
}

// sample sweep tick 49790 (oracle: face 3594), from tick 49789
const std::vector<Vec3f> kSampleSweep49790 = {
    Vec3f{-0x1.711cc4p-3f, -0x1.15c85cp-4f, 0x1.5900a8p-1f},
    Vec3f{-0x1.f9b916p-4f, -0x1.0740acp-3f, 0x1.779274p-1f},
};
// sample sweep tick 119545 (oracle: face 9782), from tick 119544
const std::vector<Vec3f> kSampleSweep119545 = {
    Vec3f{-0x1.372ed4p-2f, -0x1.7ba4dp-7f, 0x1.1418e8p+0f},
    Vec3f{-0x1.74f5bep-3f, -0x1.a4a194p-4f, 0x1.176768p+0f},
};
// sample ridges tick 99963 (oracle: face 131000), from tick 99962
const std::vector<Vec3f> kSampleRidges99963 = {
    Vec3f{-0x1.9478bp-5f, 0x1.a84c98p-2f, 0x1.a10842p+0f},
    Vec3f{-0x1.4df7bp-7f, 0x1.739cbp-3f, 0x1.995202p+0f},
};
// sample ridges tick 102028 (oracle: face 122195), from tick 101967
const std::vector<Vec3f> kSampleRidges102028 = {
    Vec3f{-0x1.5cb00ap-2f, -0x1.403e9ap-5f, 0x1.d02434p-1f},  Vec3f{-0x1.969d5ep-2f, -0x1.3363dp-4f, 0x1.d6512ap-1f},
    Vec3f{-0x1.d08abp-2f, -0x1.c6a85p-4f, 0x1.dc7e2p-1f},     Vec3f{-0x1.053c02p-1f, -0x1.2cf668p-3f, 0x1.e2ab16p-1f},
    Vec3f{-0x1.2232acp-1f, -0x1.7698aap-3f, 0x1.e8d80ep-1f},  Vec3f{-0x1.3f2954p-1f, -0x1.c03aeap-3f, 0x1.ef0504p-1f},
    Vec3f{-0x1.5c2p-1f, -0x1.04ee96p-2f, 0x1.f531fap-1f},     Vec3f{-0x1.7916a8p-1f, -0x1.29bfb6p-2f, 0x1.fb5efp-1f},
    Vec3f{-0x1.928164p-1f, -0x1.422322p-2f, 0x1.8238f2p-1f},  Vec3f{-0x1.abec1ep-1f, -0x1.5a868ep-2f, 0x1.0912f4p-1f},
    Vec3f{-0x1.c556dap-1f, -0x1.72e9fap-2f, 0x1.1fd9fp-2f},   Vec3f{-0x1.dec196p-1f, -0x1.8b4d68p-2f, 0x1.6c6fap-5f},
    Vec3f{-0x1.f82c5p-1f, -0x1.a3b0d2p-2f, -0x1.897cp-3f},    Vec3f{-0x1.08cb86p+0f, -0x1.bc144p-2f, -0x1.b70ap-2f},
    Vec3f{-0x1.1580e4p+0f, -0x1.d477acp-2f, -0x1.54aafcp-1f}, Vec3f{-0x1.223642p+0f, -0x1.ecdb18p-2f, -0x1.cdd0fcp-1f},
    Vec3f{-0x1.2eebap+0f, -0x1.029f42p-1f, -0x1.237b7cp+0f},  Vec3f{-0x1.3ba0fcp+0f, -0x1.0ed0f8p-1f, -0x1.600e78p+0f},
    Vec3f{-0x1.48565cp+0f, -0x1.1b02aep-1f, -0x1.9ca17cp+0f}, Vec3f{-0x1.550bb8p+0f, -0x1.273464p-1f, -0x1.d93478p+0f},
    Vec3f{-0x1.219ec6p+0f, -0x1.16d0dp-1f, -0x1.b1215p+0f},   Vec3f{-0x1.dc63acp-1f, -0x1.066d3ep-1f, -0x1.890e2ap+0f},
    Vec3f{-0x1.7589c8p-1f, -0x1.ec1354p-2f, -0x1.60fb02p+0f}, Vec3f{-0x1.0eafe6p-1f, -0x1.cb4c2cp-2f, -0x1.38e7dcp+0f},
    Vec3f{-0x1.4fac08p-2f, -0x1.aa8508p-2f, -0x1.10d4b4p+0f}, Vec3f{-0x1.03f08p-3f, -0x1.89bdep-2f, -0x1.d1831ap-1f},
    Vec3f{0x1.2eeep-4f, -0x1.68f6bap-2f, -0x1.815cdp-1f},     Vec3f{0x1.196f48p-2f, -0x1.482f92p-2f, -0x1.31368p-1f},
    Vec3f{0x1.e72308p-2f, -0x1.27686ep-2f, -0x1.c22068p-2f},  Vec3f{0x1.5a6b68p-1f, -0x1.06a146p-2f, -0x1.21d3c8p-2f},
    Vec3f{0x1.32aeb4p-1f, -0x1.07672p-2f, -0x1.946a12p-3f},   Vec3f{0x1.0af202p-1f, -0x1.082cf8p-2f, -0x1.ca5928p-4f},
    Vec3f{0x1.c66a9ep-2f, -0x1.08f2d2p-2f, -0x1.af78cp-6f},   Vec3f{0x1.76f138p-2f, -0x1.09b8acp-2f, 0x1.e539ap-5f},
    Vec3f{0x1.781932p-2f, -0x1.0a432p-2f, 0x1.e1b2b2p-5f},    Vec3f{0x1.7632ccp-2f, -0x1.09b41ep-2f, 0x1.e83ae2p-5f},
    Vec3f{0x1.76f3b8p-2f, -0x1.08959ep-2f, 0x1.e8b6fp-5f},    Vec3f{0x1.774ffap-2f, -0x1.09ddccp-2f, 0x1.e9220ep-5f},
    Vec3f{0x1.770d74p-2f, -0x1.09bcf4p-2f, 0x1.e61216p-5f},   Vec3f{0x1.776d3ep-2f, -0x1.0a1b78p-2f, 0x1.dc90ecp-5f},
    Vec3f{0x1.77207ap-2f, -0x1.0ab8dcp-2f, 0x1.eca98ap-5f},   Vec3f{0x1.77a8aep-2f, -0x1.093166p-2f, 0x1.e7b7b8p-5f},
    Vec3f{0x1.76cad6p-2f, -0x1.0af88p-2f, 0x1.e42cacp-5f},    Vec3f{0x1.7702fcp-2f, -0x1.09b8bcp-2f, 0x1.da799ep-5f},
    Vec3f{0x1.782918p-2f, -0x1.08c362p-2f, 0x1.ec047p-5f},    Vec3f{0x1.778b0ep-2f, -0x1.0acf0cp-2f, 0x1.efda6p-5f},
    Vec3f{0x1.763e08p-2f, -0x1.0aa2c8p-2f, 0x1.e3c192p-5f},   Vec3f{0x1.765344p-2f, -0x1.08c716p-2f, 0x1.db8ecep-5f},
    Vec3f{0x1.76d4fp-2f, -0x1.0a783p-2f, 0x1.e65274p-5f},     Vec3f{0x1.77614ap-2f, -0x1.09f6c2p-2f, 0x1.ec0e4p-5f},
    Vec3f{0x1.e13322p-2f, -0x1.08da44p-2f, -0x1.bcd5e8p-5f},  Vec3f{0x1.25827cp-1f, -0x1.07bdc4p-2f, -0x1.596e84p-3f},
    Vec3f{0x1.5a6b68p-1f, -0x1.06a146p-2f, -0x1.21d3c6p-2f},  Vec3f{0x1.40ae94p-1f, -0x1.f6644ep-3f, -0x1.178a9p-5f},
    Vec3f{0x1.26f1bep-1f, -0x1.df861p-3f, 0x1.b7e244p-3f},    Vec3f{0x1.0d34eap-1f, -0x1.c8a7dp-3f, 0x1.dad396p-2f},
    Vec3f{0x1.e6f028p-2f, -0x1.b1c992p-3f, 0x1.6cdb04p-1f},   Vec3f{0x1.b3768p-2f, -0x1.9aeb54p-3f, 0x1.ec4c3cp-1f},
    Vec3f{0x1.7ffcd6p-2f, -0x1.840d16p-3f, 0x1.35debcp+0f},   Vec3f{0x1.4c832cp-2f, -0x1.6d2ed8p-3f, 0x1.759758p+0f},
    Vec3f{0x1.03bbf2p-2f, -0x1.fcbe7p-4f, 0x1.80b4b4p+0f},    Vec3f{0x1.75e97p-3f, -0x1.1f1f3p-4f, 0x1.8bd212p+0f},
};
// monstree sweep tick 68818 (oracle: face 192263), from tick 68760
const std::vector<Vec3f> kMonstreeSweep68818 = {
    Vec3f{-0x1.5ed1acp+0f, -0x1.96a4ep-3f, 0x1.7b4b62p+2f}, Vec3f{-0x1.dd49dp-1f, -0x1.2c8a5p-1f, 0x1.891a16p+2f},
    Vec3f{-0x1.f9e08p-2f, -0x1.f36b68p-1f, 0x1.96e8c8p+2f}, Vec3f{-0x1.c96bp-5f, -0x1.5d2644p+0f, 0x1.a4b77cp+2f},
    Vec3f{0x1.8785cp-2f, -0x1.c096d4p+0f, 0x1.b2863p+2f},   Vec3f{0x1.a41c8p-1f, -0x1.1203b2p+1f, 0x1.c054e4p+2f},
    Vec3f{0x1.423b08p+0f, -0x1.43bbfap+1f, 0x1.ce2398p+2f}, Vec3f{0x1.b267dp+0f, -0x1.75743ep+1f, 0x1.dbf24cp+2f},
    Vec3f{0x1.114a4cp+1f, -0x1.a72c86p+1f, 0x1.e9c1p+2f},   Vec3f{0x1.4960b4p+1f, -0x1.d8e4d2p+1f, 0x1.f78fb4p+2f},
    Vec3f{0x1.817718p+1f, -0x1.054e8cp+2f, 0x1.02af34p+3f}, Vec3f{0x1.b98d78p+1f, -0x1.1e2abp+2f, 0x1.09968ep+3f},
    Vec3f{0x1.f1a3d8p+1f, -0x1.3706dp+2f, 0x1.107de8p+3f},  Vec3f{0x1.14dd2p+2f, -0x1.4fe2f4p+2f, 0x1.176542p+3f},
    Vec3f{0x1.30e854p+2f, -0x1.68bf18p+2f, 0x1.1e4c9cp+3f}, Vec3f{0x1.4cf384p+2f, -0x1.819b3cp+2f, 0x1.2533f6p+3f},
    Vec3f{0x1.68feb8p+2f, -0x1.9a776p+2f, 0x1.2c1b5p+3f},   Vec3f{0x1.5d2154p+2f, -0x1.5aedc8p+2f, 0x1.2dfc9cp+3f},
    Vec3f{0x1.5143fp+2f, -0x1.1b643p+2f, 0x1.2fddeap+3f},   Vec3f{0x1.45668cp+2f, -0x1.b7b53p+1f, 0x1.31bf36p+3f},
    Vec3f{0x1.398926p+2f, -0x1.38a1fep+1f, 0x1.33a084p+3f}, Vec3f{0x1.2dabc2p+2f, -0x1.731dap+0f, 0x1.3581dp+3f},
    Vec3f{0x1.21ce5ep+2f, -0x1.d3ddp-2f, 0x1.37631ep+3f},   Vec3f{0x1.15f0fap+2f, 0x1.125e4p-1f, 0x1.39446ap+3f},
    Vec3f{0x1.0e1e4p+2f, 0x1.3d7c4cp+0f, 0x1.20ac88p+3f},   Vec3f{0x1.064b84p+2f, 0x1.f1c976p+0f, 0x1.0814a8p+3f},
    Vec3f{0x1.fcf192p+1f, 0x1.530b5p+1f, 0x1.def98ep+2f},   Vec3f{0x1.ed4c1cp+1f, 0x1.ad31e6p+1f, 0x1.adc9ccp+2f},
    Vec3f{0x1.dda6a6p+1f, 0x1.03ac3cp+2f, 0x1.7c9a0ap+2f},  Vec3f{0x1.ce013p+1f, 0x1.30bf88p+2f, 0x1.4b6a48p+2f},
    Vec3f{0x1.9e4432p+1f, 0x1.1e292ep+2f, 0x1.74e2a6p+2f},  Vec3f{0x1.6e8734p+1f, 0x1.0b92d4p+2f, 0x1.9e5b04p+2f},
    Vec3f{0x1.3eca38p+1f, 0x1.f1f8f2p+1f, 0x1.c7d362p+2f},  Vec3f{0x1.0f0d38p+1f, 0x1.cccc3cp+1f, 0x1.f14bcp+2f},
    Vec3f{0x1.bea078p+0f, 0x1.a79f88p+1f, 0x1.0d621p+3f},   Vec3f{0x1.5f267cp+0f, 0x1.8272d4p+1f, 0x1.221e3ep+3f},
    Vec3f{0x1.ff5908p-1f, 0x1.5d462p+1f, 0x1.36da6cp+3f},   Vec3f{0x1.406508p-1f, 0x1.38196ap+1f, 0x1.4b969cp+3f},
    Vec3f{0x1.02e22p-2f, 0x1.12ecb6p+1f, 0x1.6052ccp+3f},   Vec3f{-0x1.ec17p-4f, 0x1.db8004p+0f, 0x1.750efap+3f},
    Vec3f{-0x1.f8edcp-2f, 0x1.912698p+0f, 0x1.89cb28p+3f},  Vec3f{-0x1.bb6adp-1f, 0x1.46cd3p+0f, 0x1.9e8758p+3f},
    Vec3f{-0x1.3449f4p-2f, 0x1.80eaf4p-1f, 0x1.9791cep+3f}, Vec3f{0x1.0e41b8p-2f, 0x1.d0ee2p-3f, 0x1.909c46p+3f},
    Vec3f{0x1.a866b4p-1f, -0x1.30e7c8p-2f, 0x1.89a6bcp+3f}, Vec3f{0x1.64d644p+0f, -0x1.a5235p-1f, 0x1.82b132p+3f},
    Vec3f{0x1.f57934p+0f, -0x1.58e96p+0f, 0x1.7bbbaap+3f},  Vec3f{0x1.430e0ep+1f, -0x1.df4114p+0f, 0x1.74c62p+3f},
    Vec3f{0x1.8b5f84p+1f, -0x1.32cc64p+1f, 0x1.6dd098p+3f}, Vec3f{0x1.d3b0f8p+1f, -0x1.75f84p+1f, 0x1.66db0ep+3f},
    Vec3f{0x1.0e0138p+2f, -0x1.b9241cp+1f, 0x1.5fe584p+3f}, Vec3f{0x1.3229f4p+2f, -0x1.fc4ff8p+1f, 0x1.58effcp+3f},
    Vec3f{0x1.5652aep+2f, -0x1.1fbde8p+2f, 0x1.51fa72p+3f}, Vec3f{0x1.7a7b68p+2f, -0x1.4153d6p+2f, 0x1.4b04e8p+3f},
    Vec3f{0x1.9ea424p+2f, -0x1.62e9c2p+2f, 0x1.440f6p+3f},  Vec3f{0x1.c2ccdep+2f, -0x1.847fbp+2f, 0x1.3d19d6p+3f},
    Vec3f{0x1.e6f59ap+2f, -0x1.a6159ep+2f, 0x1.36244cp+3f}, Vec3f{0x1.058f28p+3f, -0x1.c7ab8cp+2f, 0x1.2f2ec4p+3f},
    Vec3f{0x1.17a388p+3f, -0x1.e94178p+2f, 0x1.28393ap+3f},
};
// monstree ridges tick 10069 (oracle: face 409735; found after the first fix), from tick 10043
const std::vector<Vec3f> kMonstreeRidges10069 = {
    Vec3f{-0x1.35c6e2p+0f, 0x1.91bdecp-1f, 0x1.94f79ap+2f}, Vec3f{-0x1.490b7ep+0f, 0x1.91bdecp-1f, 0x1.93e016p+2f},
    Vec3f{-0x1.5c501ap+0f, 0x1.91bdecp-1f, 0x1.92c894p+2f}, Vec3f{-0x1.6f94b6p+0f, 0x1.91bdecp-1f, 0x1.91b11p+2f},
    Vec3f{-0x1.82d95p+0f, 0x1.91bdecp-1f, 0x1.90998ep+2f},  Vec3f{-0x1.961decp+0f, 0x1.91bdecp-1f, 0x1.8f820ap+2f},
    Vec3f{-0x1.a96288p+0f, 0x1.91bdecp-1f, 0x1.8e6a88p+2f}, Vec3f{-0x1.bca724p+0f, 0x1.91bdecp-1f, 0x1.8d5304p+2f},
    Vec3f{-0x1.b07d2ap+0f, 0x1.90ae26p-1f, 0x1.7fe874p+2f}, Vec3f{-0x1.a45332p+0f, 0x1.8f9e62p-1f, 0x1.727de4p+2f},
    Vec3f{-0x1.982938p+0f, 0x1.8e8e9cp-1f, 0x1.651354p+2f}, Vec3f{-0x1.1380c2p+1f, 0x1.c1291p-2f, 0x1.753fc4p+2f},
    Vec3f{-0x1.5aece8p+1f, 0x1.94d3ap-4f, 0x1.856c32p+2f},  Vec3f{-0x1.553396p+1f, 0x1.a51afap-4f, 0x1.863e6p+2f},
    Vec3f{-0x1.4f7a46p+1f, 0x1.b56254p-4f, 0x1.87108cp+2f}, Vec3f{-0x1.49c0f4p+1f, 0x1.c5a9aep-4f, 0x1.87e2bap+2f},
    Vec3f{-0x1.4407a4p+1f, 0x1.d5f108p-4f, 0x1.88b4e8p+2f}, Vec3f{-0x1.3e4e52p+1f, 0x1.e63862p-4f, 0x1.898716p+2f},
    Vec3f{-0x1.389502p+1f, 0x1.f67fbcp-4f, 0x1.8a5942p+2f}, Vec3f{-0x1.32dbbp+1f, 0x1.03638ap-3f, 0x1.8b2b7p+2f},
    Vec3f{-0x1.2d226p+1f, 0x1.0b8738p-3f, 0x1.8bfd9ep+2f},  Vec3f{-0x1.27690ep+1f, 0x1.13aae4p-3f, 0x1.8ccfcap+2f},
    Vec3f{-0x1.21afbep+1f, 0x1.1bce92p-3f, 0x1.8da1f8p+2f}, Vec3f{-0x1.1bf66cp+1f, 0x1.23f23ep-3f, 0x1.8e7426p+2f},
    Vec3f{-0x1.163d1cp+1f, 0x1.2c15ecp-3f, 0x1.8f4652p+2f}, Vec3f{-0x1.1083cap+1f, 0x1.343998p-3f, 0x1.90188p+2f},
    Vec3f{-0x1.0aca78p+1f, 0x1.3c5d46p-3f, 0x1.90eaaep+2f},
};
// seed 3: sample holes tick 2428 (oracle: face 131417), from tick 2372; the sample of seed 3
const std::vector<Vec3f> kSample3Holes2428 = {
    Vec3f{-0x1.1bb5d4p-3f, 0x1.267144p-1f, 0x1.cad266p+0f}, Vec3f{-0x1.20285cp-3f, 0x1.2922e4p-1f, 0x1.cafd42p+0f},
    Vec3f{-0x1.249ae4p-3f, 0x1.2bd482p-1f, 0x1.cb282p+0f},  Vec3f{-0x1.290d6cp-3f, 0x1.2e8622p-1f, 0x1.cb52fcp+0f},
    Vec3f{-0x1.2d7ff4p-3f, 0x1.3137cp-1f, 0x1.cb7ddap+0f},  Vec3f{-0x1.31f27cp-3f, 0x1.33e96p-1f, 0x1.cba8b6p+0f},
    Vec3f{-0x1.366504p-3f, 0x1.369bp-1f, 0x1.cbd394p+0f},   Vec3f{-0x1.3ad78cp-3f, 0x1.394cap-1f, 0x1.cbfe7p+0f},
    Vec3f{-0x1.3f4a14p-3f, 0x1.3bfe3ep-1f, 0x1.cc294ep+0f}, Vec3f{-0x1.43bc9cp-3f, 0x1.3eafdep-1f, 0x1.cc542ap+0f},
    Vec3f{-0x1.482f24p-3f, 0x1.41617cp-1f, 0x1.cc7f08p+0f}, Vec3f{-0x1.4ca1acp-3f, 0x1.44131cp-1f, 0x1.cca9e4p+0f},
    Vec3f{-0x1.511434p-3f, 0x1.46c4bcp-1f, 0x1.ccd4c2p+0f}, Vec3f{-0x1.5586bcp-3f, 0x1.49765cp-1f, 0x1.ccffap+0f},
    Vec3f{-0x1.59f944p-3f, 0x1.4c27fap-1f, 0x1.cd2a7cp+0f}, Vec3f{-0x1.5e6bccp-3f, 0x1.4ed998p-1f, 0x1.cd555ap+0f},
    Vec3f{-0x1.62de54p-3f, 0x1.518b38p-1f, 0x1.cd8036p+0f}, Vec3f{-0x1.6750dcp-3f, 0x1.543cd8p-1f, 0x1.cdab14p+0f},
    Vec3f{-0x1.6bc364p-3f, 0x1.56ee78p-1f, 0x1.cdd5fp+0f},  Vec3f{-0x1.7035ecp-3f, 0x1.59a016p-1f, 0x1.ce00cep+0f},
    Vec3f{-0x1.74a874p-3f, 0x1.5c51b6p-1f, 0x1.ce2baap+0f}, Vec3f{-0x1.791afcp-3f, 0x1.5f0354p-1f, 0x1.ce5688p+0f},
    Vec3f{-0x1.7d8d84p-3f, 0x1.61b4f4p-1f, 0x1.ce8164p+0f}, Vec3f{-0x1.82000cp-3f, 0x1.646694p-1f, 0x1.ceac42p+0f},
    Vec3f{-0x1.867294p-3f, 0x1.671834p-1f, 0x1.ced71ep+0f}, Vec3f{-0x1.8ae51cp-3f, 0x1.69c9d2p-1f, 0x1.cf01fcp+0f},
    Vec3f{-0x1.ddb858p-3f, 0x1.613bap-1f, 0x1.cf0b76p+0f},  Vec3f{-0x1.1845c8p-2f, 0x1.58ad6cp-1f, 0x1.cf14fp+0f},
    Vec3f{-0x1.41af66p-2f, 0x1.501f3ap-1f, 0x1.cf1e6cp+0f}, Vec3f{-0x1.6b1904p-2f, 0x1.479108p-1f, 0x1.cf27e6p+0f},
    Vec3f{-0x1.d6f652p-3f, 0x1.d85458p-2f, 0x1.e3b412p+0f}, Vec3f{-0x1.af7538p-4f, 0x1.2186ap-2f, 0x1.f8403cp+0f},
    Vec3f{0x1.3c08cp-6f, 0x1.aae3ap-4f, 0x1.066634p+1f},    Vec3f{0x1.4d4fa8p-6f, 0x1.a9dd84p-4f, 0x1.04d652p+1f},
    Vec3f{0x1.5e969p-6f, 0x1.a8d76ap-4f, 0x1.034672p+1f},   Vec3f{0x1.6fdd76p-6f, 0x1.a7d14ep-4f, 0x1.01b69p+1f},
    Vec3f{0x1.81245ep-6f, 0x1.a6cb34p-4f, 0x1.0026aep+1f},  Vec3f{0x1.926b46p-6f, 0x1.a5c518p-4f, 0x1.fd2d9cp+0f},
    Vec3f{0x1.a3b22cp-6f, 0x1.a4befep-4f, 0x1.fa0dd8p+0f},  Vec3f{0x1.b4f914p-6f, 0x1.a3b8e2p-4f, 0x1.f6ee16p+0f},
    Vec3f{0x1.c63ffcp-6f, 0x1.a2b2c6p-4f, 0x1.f3ce54p+0f},  Vec3f{0x1.d786e4p-6f, 0x1.a1acacp-4f, 0x1.f0ae9p+0f},
    Vec3f{0x1.e8cdccp-6f, 0x1.a0a69p-4f, 0x1.ed8ecep+0f},   Vec3f{0x1.fa14bp-6f, 0x1.9fa076p-4f, 0x1.ea6f0cp+0f},
    Vec3f{0x1.05adccp-5f, 0x1.9e9a5ap-4f, 0x1.e74f48p+0f},  Vec3f{0x1.0e514p-5f, 0x1.9d944p-4f, 0x1.e42f86p+0f},
    Vec3f{0x1.16f4b4p-5f, 0x1.9c8e24p-4f, 0x1.e10fc4p+0f},  Vec3f{-0x1.be9ea8p-5f, 0x1.00e9e4p-4f, 0x1.df4d32p+0f},
    Vec3f{-0x1.250c8p-3f, 0x1.95169p-6f, 0x1.dd8a9ep+0f},   Vec3f{-0x1.da7158p-3f, -0x1.b2f4dp-7f, 0x1.dbc80cp+0f},
    Vec3f{-0x1.ad1822p-3f, -0x1.eeb14p-9f, 0x1.dc38bp+0f},  Vec3f{-0x1.7fbeecp-3f, 0x1.77386p-8f, 0x1.dca956p+0f},
    Vec3f{-0x1.5265b8p-3f, 0x1.f2e4acp-7f, 0x1.dd19fap+0f}, Vec3f{-0x1.250c8p-3f, 0x1.951698p-6f, 0x1.dd8a9ep+0f},
    Vec3f{-0x1.ef6698p-4f, 0x1.185d6ap-5f, 0x1.ddfb44p+0f}, Vec3f{-0x1.94b42cp-4f, 0x1.662f8ap-5f, 0x1.de6be8p+0f},
    Vec3f{-0x1.3a01c4p-4f, 0x1.b401a8p-5f, 0x1.dedc8cp+0f},
};

// monstree holes tick 95973 (oracle: face 409647; found with vertex order by first use), from
// tick 95956
const std::vector<Vec3f> kMonstreeHoles95973 = {
    Vec3f{-0x1.5e5a32p+0f, 0x1.a0385ep-1f, 0x1.908f04p+2f}, Vec3f{-0x1.3f1596p+0f, 0x1.870c5ap-1f, 0x1.95c2a2p+2f},
    Vec3f{-0x1.1fd0fcp+0f, 0x1.6de058p-1f, 0x1.9af64p+2f},  Vec3f{-0x1.008c6p+0f, 0x1.54b454p-1f, 0x1.a029dcp+2f},
    Vec3f{-0x1.c28f8ep-1f, 0x1.3b8854p-1f, 0x1.a55d7ap+2f}, Vec3f{-0x1.840658p-1f, 0x1.225c5p-1f, 0x1.aa9118p+2f},
    Vec3f{-0x1.9d0a08p-1f, 0x1.2c6deap-1f, 0x1.a87c72p+2f}, Vec3f{-0x1.b60db6p-1f, 0x1.367f86p-1f, 0x1.a667cep+2f},
    Vec3f{-0x1.cf1164p-1f, 0x1.40912p-1f, 0x1.a45328p+2f},  Vec3f{-0x1.e81514p-1f, 0x1.4aa2bap-1f, 0x1.a23e82p+2f},
    Vec3f{-0x1.008c62p+0f, 0x1.54b456p-1f, 0x1.a029dcp+2f}, Vec3f{-0x1.0d0e38p+0f, 0x1.5ec5fp-1f, 0x1.9e1538p+2f},
    Vec3f{-0x1.19901p+0f, 0x1.68d78ap-1f, 0x1.9c0092p+2f},  Vec3f{-0x1.2611e8p+0f, 0x1.72e926p-1f, 0x1.99ebecp+2f},
    Vec3f{-0x1.3293cp+0f, 0x1.7cfacp-1f, 0x1.97d746p+2f},   Vec3f{-0x1.3f1598p+0f, 0x1.870c5cp-1f, 0x1.95c2a2p+2f},
    Vec3f{-0x1.4b976ep+0f, 0x1.911df6p-1f, 0x1.93adfcp+2f}, Vec3f{-0x1.581946p+0f, 0x1.9b2f9p-1f, 0x1.919956p+2f},
};

TEST(StressRegression, SampleSweepEntryAtTick49790StaysOnTheFrontSide) {
  EXPECT_EQ(first_pop_through(sample_mesh(), kSampleSweep49790), "");
}

TEST(StressRegression, SampleSweepEntryAtTick119545StaysOnTheFrontSide) {
  EXPECT_EQ(first_pop_through(sample_mesh(), kSampleSweep119545), "");
}

TEST(StressRegression, SampleRidgeEntryAtTick99963StaysOnTheFrontSide) {
  EXPECT_EQ(first_pop_through(sample_mesh(), kSampleRidges99963), "");
}

TEST(StressRegression, SampleRidgeHoldAtTick102028StaysOnTheFrontSide) {
  EXPECT_EQ(first_pop_through(sample_mesh(), kSampleRidges102028), "");
}

TEST(StressRegression, SampleOfSeed3HoleSlideAtTick2428StaysOnTheFrontSide) {
  EXPECT_EQ(first_pop_through(make_sample_mesh(3), kSample3Holes2428), "");
}

TEST(StressRegression, MonstreeSweepHoldAtTick68818StaysOnTheFrontSide) {
  TANGIBLE_REQUIRE_SHARED(kMonstree);
  EXPECT_EQ(first_pop_through(monstree_mesh(), kMonstreeSweep68818), "");
}

TEST(StressRegression, MonstreeRidgeReleaseAtTick10069StaysOnTheFrontSide) {
  TANGIBLE_REQUIRE_SHARED(kMonstree);
  EXPECT_EQ(first_pop_through(monstree_mesh(), kMonstreeRidges10069), "");
}

// A crossing onto a sheet folded back behind the face the proxy was on.
TEST(StressRegression, MonstreeFoldAtTick95973StaysOnTheFrontSide) {
  TANGIBLE_REQUIRE_SHARED(kMonstree);
  EXPECT_EQ(first_pop_through(monstree_mesh(), kMonstreeHoles95973), "");
}

}  // namespace
}  // namespace tangible
