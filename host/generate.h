// `kdswap generate SPEC OUT [--type T]`: writes a generator's volume (marschner-lobb:N,
// sphere:N) to a raw or NIfTI file slab by slab, so that volumes larger than memory (the
// 1024³ demonstration in docs/cluster.md) can be made on any machine; and a vector field's
// (rotation:N, ..., src/flow/vector_fields.h) whole, to .vti, .nrrd, .nii or raw.
#pragma once

#include <string>

namespace kdswap::host {

struct GenerateOptions {
    std::string spec;  // a generator, as --volume takes it
    std::string
        out;  // .raw (any name but .nii/.nii.gz), .nii or .nii.gz; vectors: also .vti, .nrrd
    std::string type = "f32";  // f32, f64, u8 or u16 (integers: v·255 or v·65535)
};

// Prints one line (what was written, and the --raw-* flags that read it back); returns 0.
// Throws kdswap::Error.
int runGenerate(const GenerateOptions& options);

}  // namespace kdswap::host
