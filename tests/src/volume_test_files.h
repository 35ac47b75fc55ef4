// What the reader tests share: paths in the test build's tmp/ and tests/data, whole-file reads
// and writes, the one-line error contract, and a sub-box compared voxel by voxel.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "src/io/volume_io.h"
#include "src/log.h"

namespace kdswap::test {

inline std::string tmpPath(const std::string& name) {
    return std::string(KDSWAP_TEST_TMP) + "/" + name;
}
inline std::string dataPath(const std::string& name) {
    return std::string(KDSWAP_SOURCE_DIR) + "/tests/data/" + name;
}

inline std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

inline void spit(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Expects openVolume (and a full read) to throw one line that names the file and says `what`.
inline void expectError(const std::string& spec, const std::string& what,
                        const RawLayout* raw = nullptr) {
    try {
        auto source = openVolume(spec, raw);
        source->read(source->info().indexBox());
        ADD_FAILURE() << spec << ": expected an error containing '" << what << "'";
    } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find(what), std::string::npos) << message;
        EXPECT_NE(message.find(spec), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
}

// Reads `sub` from `source` and compares each voxel with `expected(x, y, z)`.
inline void expectSubBox(VolumeSource& source, const Box3i& sub,
                         const std::function<float(int, int, int)>& expected) {
    const VolumeRegion part = source.read(sub);
    ASSERT_EQ(part.box, sub);
    for (int z = sub.lo.z; z < sub.hi.z; ++z)
        for (int y = sub.lo.y; y < sub.hi.y; ++y)
            for (int x = sub.lo.x; x < sub.hi.x; ++x)
                ASSERT_EQ(part.at({x, y, z}), expected(x, y, z))
                    << "sub-box voxel " << x << "," << y << "," << z;
}

}  // namespace kdswap::test
