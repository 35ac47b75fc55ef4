// `kdswap compare A B`: how far two images of one scene are apart (the measure the tests and
// docs/PERFORMANCE.md use): PSNR over RGBA (peak 1), the largest channel difference, and how
// many pixels differ by more than a threshold in some channel.
#pragma once

#include <string>

namespace kdswap::host {

struct CompareOptions {
    std::string a, b;         // PNG or EXR, of one size
    double threshold = 0.01;  // a pixel counts as different above this in some channel
    std::string diff;         // optional PNG of |a − b| × diffGain
    double diffGain = 10.0;
};

// Prints one line; returns 0. Throws kdswap::Error for an unreadable file or sizes that differ.
int runCompare(const CompareOptions& options);

}  // namespace kdswap::host
