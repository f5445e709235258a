#include <dicraster/element.hpp>

namespace dicraster {

std::string_view elementName(ElementType type) {
    switch (type) {
        case ElementType::Tri3: return "tri3";
        case ElementType::Tri6: return "tri6";
        case ElementType::Quad4: return "quad4";
        case ElementType::Quad8: return "quad8";
        case ElementType::Quad9: return "quad9";
    }
    return "unknown";
}

}  // namespace dicraster
