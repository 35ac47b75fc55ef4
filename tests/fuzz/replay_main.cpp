// Replays files through a fuzz target without libFuzzer: the sanitizer build (GCC, ASan and
// UBSan) links each tests/fuzz/fuzz_*.cpp with this main and runs it over the target's seed
// corpus and regression inputs (ctest label fuzz), so that CI checks every input the fuzzers
// ever kept without a third build by clang. The mutation runs stay in scripts/fuzz.sh.
//
//     fuzz_replay_T FILE_OR_FOLDER...
//
// A finding ends the process as it would under libFuzzer: a sanitizer report aborts it (or exits
// with the sanitizer's exit code), an exception other than kdswap::Error escapes the target and
// terminates it. Exits 1 when the arguments name no input at all, so an empty or misnamed corpus
// cannot pass.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
    std::vector<std::string> inputs;
    for (int i = 1; i < argc; ++i) {
        std::error_code error;
        if (std::filesystem::is_directory(argv[i], error)) {
            for (const auto& entry : std::filesystem::directory_iterator(argv[i], error))
                if (entry.is_regular_file()) inputs.push_back(entry.path().string());
        } else if (std::filesystem::is_regular_file(argv[i], error)) {
            inputs.emplace_back(argv[i]);
        } else {
            std::fprintf(stderr, "fuzz replay: %s: no such file or folder\n", argv[i]);
            return 1;
        }
    }
    if (inputs.empty()) {
        std::fprintf(stderr, "fuzz replay: no inputs in the arguments\n");
        return 1;
    }
    std::sort(inputs.begin(), inputs.end());
    for (const std::string& path : inputs) {
        std::ifstream in(path, std::ios::binary);
        const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                      std::istreambuf_iterator<char>());
        // libFuzzer hands the target a buffer of exactly the input's size: so does this, so
        // that ASan sees a read one past the end.
        std::vector<std::uint8_t> data(bytes.begin(), bytes.end());
        std::printf("replay %s (%zu bytes)\n", path.c_str(), data.size());
        std::fflush(stdout);
        LLVMFuzzerTestOneInput(data.empty() ? nullptr : data.data(), data.size());
    }
    std::printf("fuzz replay: %zu inputs, no finding\n", inputs.size());
    return 0;
}
