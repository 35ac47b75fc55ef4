// Names of the blend operators (compositor/blend_op.h), for the command line and reports.
#include "compositor/blend_op.h"

namespace kdswap::comp {

const char* blendOpName(BlendOp op) {
    switch (op) {
        case BlendOp::Over:
            return "over";
        case BlendOp::Max:
            return "max";
        case BlendOp::Min:
            return "min";
        case BlendOp::Sum:
            return "sum";
    }
    return "?";
}

std::optional<BlendOp> parseBlendOp(std::string_view name) {
    for (BlendOp op : kBlendOps)
        if (name == blendOpName(op)) return op;
    return std::nullopt;
}

}  // namespace kdswap::comp
