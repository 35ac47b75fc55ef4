// NIfTI through gzip (.nii.gz): the input is compressed here, so that mutations reach the
// header and data parsers behind the decoder.
#include <zlib.h>

#include <cstdlib>

#include "tests/fuzz/fuzz_input.h"
#include "tests/fuzz/fuzz_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = kdswap::fuzz::scratchDir() + "/input.nii.gz";
    gzFile gz = ::gzopen(path.c_str(), "wb1");
    if (!gz) std::abort();
    if (size && ::gzwrite(gz, data, static_cast<unsigned>(size)) != static_cast<int>(size))
        std::abort();
    ::gzclose(gz);
    kdswap::fuzz::openAndRead(path, nullptr);
    return 0;
}
