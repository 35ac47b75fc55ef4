// The loops over the scene-wide parameter table: the scene reader, the writer and the
// viewer's state (see scene_parameters.h).
#include "host/scene_parameters.h"

#include <nlohmann/json.hpp>

#include "host/options.h"
#include "src/log.h"

namespace kdswap::host {

std::string sceneSection(const SceneParameter& p) {
    const std::string key = p.key;
    const std::size_t dot = key.find('.');
    return dot == std::string::npos ? std::string() : key.substr(0, dot);
}

std::string sceneField(const SceneParameter& p) {
    const std::string key = p.key;
    const std::size_t dot = key.find('.');
    return dot == std::string::npos ? key : key.substr(dot + 1);
}

std::vector<std::string> sceneSections() {
    std::vector<std::string> sections;
    for (const SceneParameter& p : sceneParameters()) {
        const std::string s = sceneSection(p);
        bool known = s.empty();
        for (const std::string& k : sections) known = known || k == s;
        if (!known) sections.push_back(s);
    }
    return sections;
}

void applySceneParametersJson(const Json& scene, const std::string& path, const std::string& folder,
                              RenderOptions& o) {
    for (const std::string& section : sceneSections()) {
        if (!scene.contains(section)) continue;
        std::vector<std::string> fields;
        for (const SceneParameter& p : sceneParameters())
            if (sceneSection(p) == section) fields.push_back(sceneField(p));
        checkKeys(scene[section], fmt(path, ": ", section), fields);
    }
    for (const SceneParameter& p : sceneParameters()) {
        const std::string section = sceneSection(p), field = sceneField(p);
        const Json* at = section.empty() ? &scene : nullptr;
        if (!section.empty() && scene.contains(section)) at = &scene[section];
        if (at && at->contains(field)) p.fromJson((*at)[field], fmt(path, ": ", p.key), folder, o);
    }
}

Json sceneParametersJson(const RenderOptions& o) {
    Json scene = Json::object();
    for (const std::string& section : sceneSections()) scene[section] = Json::object();
    for (const SceneParameter& p : sceneParameters()) {
        const Json value = p.toJson(o);
        if (value.is_null()) continue;
        const std::string section = sceneSection(p);
        (section.empty() ? scene : scene[section])[sceneField(p)] = value;
    }
    return scene;
}

Json viewerSceneState(const RenderOptions& o, const RenderParams& frame) {
    Json state = Json::object();
    for (const SceneParameter& p : sceneParameters())
        if (p.viewer) state[p.viewer] = p.viewerJson(o, frame);
    return state;
}

}  // namespace kdswap::host
