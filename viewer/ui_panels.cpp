#include "ui_panels.h"

#include <imgui.h>

#include <algorithm>
#include <sys/stat.h>

#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>

#include "app.h"

namespace autosculpt::viewer {

namespace {

struct PathDialog {
  enum class Kind { None, Open, SaveAs, Import, Export } kind = Kind::None;
  char path[1024] = {};
  std::string error;
  std::string confirmed;  // the existing file the user agreed to overwrite
};
PathDialog g_dialog;
constexpr float kTimelineHeight = 128.0f;
std::string g_error;  // the last failed action, shown in the timeline's status line

// Runs a UI action; a failure (bad input) is shown, never thrown through ImGui's frame.
template <class F>
void act(F&& f) {
  try {
    f();
    g_error.clear();
  } catch (const std::exception& e) {
    g_error = e.what();
  }
}

void open_dialog(PathDialog::Kind k, const std::string& initial) {
  g_dialog.kind = k;
  std::snprintf(g_dialog.path, sizeof g_dialog.path, "%s", initial.c_str());
  g_dialog.error.clear();
  g_dialog.confirmed.clear();
}

void disabled_note(const char* why) {
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) ImGui::SetTooltip("%s", why);
}

void menu_bar(App& app) {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("Open...", "Ctrl+O")) open_dialog(PathDialog::Kind::Open, app.session_path());
    if (ImGui::MenuItem("Save", "Ctrl+S")) act([&] { app.save(); });
    if (ImGui::MenuItem("Save as...", "Ctrl+Shift+S")) open_dialog(PathDialog::Kind::SaveAs, app.session_path());
    if (ImGui::MenuItem("Import base mesh (OBJ, PLY, glTF)...", "Ctrl+I")) open_dialog(PathDialog::Kind::Import, "");
    if (ImGui::MenuItem("Export animation (glTF)...", "Ctrl+E"))
      open_dialog(PathDialog::Kind::Export, app.session_path() + ".glb");
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    if (ImGui::MenuItem("Undo", "Ctrl+Z", false, app.doc().can_undo())) act([&] { app.undo(); });
    if (ImGui::MenuItem("Redo", "Ctrl+Shift+Z", false, app.doc().can_redo())) act([&] { app.redo(); });
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    ImGui::MenuItem("Wireframe", "W", &app.timeline.wireframe);
    ImGui::MenuItem("Onion skin", "O", &app.timeline.onion);
    if (ImGui::MenuItem("Frame selected", "F")) act([&] { app.frame_selected(); });
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

// The file dialogs' keys (GLFW key codes: ImGui 1.86 indexes its keys by them).
void dialog_shortcuts(App& app) {
  const ImGuiIO& io = ImGui::GetIO();
  if (g_dialog.kind != PathDialog::Kind::None || app.recovery_pending() || io.WantTextInput || !io.KeyCtrl) return;
  if (ImGui::IsKeyPressed('O', false)) open_dialog(PathDialog::Kind::Open, app.session_path());
  else if (ImGui::IsKeyPressed('S', false) && io.KeyShift) open_dialog(PathDialog::Kind::SaveAs, app.session_path());
  else if (ImGui::IsKeyPressed('I', false)) open_dialog(PathDialog::Kind::Import, "");
  else if (ImGui::IsKeyPressed('E', false)) open_dialog(PathDialog::Kind::Export, app.session_path() + ".glb");
}

bool path_exists(const char* p) {
  struct stat st;
  return ::stat(p, &st) == 0;
}

// Runs the dialog's action on its path. A failure keeps the dialog open with
// the error under the path and on the status line (and stderr), and changes
// nothing: the open document and its journal stay as they were.
bool run_dialog(App& app) {
  const std::string path = g_dialog.path;
  const char* what = g_dialog.kind == PathDialog::Kind::Open     ? "open"
                     : g_dialog.kind == PathDialog::Kind::SaveAs ? "save as"
                     : g_dialog.kind == PathDialog::Kind::Import ? "import" : "export";
  try {
    if (path.empty()) throw std::runtime_error("no file name given");
    const bool writes = g_dialog.kind == PathDialog::Kind::SaveAs || g_dialog.kind == PathDialog::Kind::Export;
    if (writes && path != app.session_path() && path_exists(path.c_str()) && g_dialog.confirmed != path) {
      g_dialog.confirmed = path;
      g_dialog.error = path + " exists: OK again to overwrite it";
      std::cerr << "autosculpt-viewer: " << g_dialog.error << "\n";
      return false;
    }
    if (g_dialog.kind == PathDialog::Kind::Open) app.open_session(path);
    else if (g_dialog.kind == PathDialog::Kind::SaveAs) app.save_as(path);
    else if (g_dialog.kind == PathDialog::Kind::Import) app.import_mesh(path);
    else app.export_gltf(path);
    if (g_dialog.kind == PathDialog::Kind::Import) std::cerr << "autosculpt-viewer: imported " << path << "\n";
    else std::cerr << "autosculpt-viewer: " << app.status() << "\n";
    g_error.clear();
    return true;
  } catch (const std::exception& e) {
    g_dialog.error = std::string(what) + " failed: " + e.what();
    g_error = g_dialog.error;
    std::cerr << "autosculpt-viewer: " << g_dialog.error << "\n";
    return false;
  }
}

void path_dialog(App& app) {
  if (g_dialog.kind == PathDialog::Kind::None) return;
  const char* title = g_dialog.kind == PathDialog::Kind::Open     ? "Open session"
                      : g_dialog.kind == PathDialog::Kind::SaveAs ? "Save session as"
                      : g_dialog.kind == PathDialog::Kind::Import ? "Import base mesh" : "Export glTF";
  ImGui::OpenPopup(title);
  if (ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    if (g_dialog.kind == PathDialog::Kind::Open && app.unsaved())
      ImGui::TextWrapped("Unsaved changes to %s stay in its journal: reopening it offers to recover them.",
                         app.session_path().c_str());
    // The path field keeps the keyboard while the dialog is open (again after Enter or an error, all
    // selected, so the next path is typed over it).
    if (ImGui::IsWindowAppearing() || !ImGui::IsAnyItemActive()) ImGui::SetKeyboardFocusHere();
    ImGui::SetNextItemWidth(520);
    // Only a fresh press of Enter acts: a held one (key repeat) must not confirm an overwrite by itself.
    const bool fresh_enter = ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Enter), false) ||
                             ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_KeyPadEnter), false);
    const bool enter = ImGui::InputText("path", g_dialog.path, sizeof g_dialog.path,
                                        ImGuiInputTextFlags_EnterReturnsTrue | ImGuiInputTextFlags_AutoSelectAll) &&
                       fresh_enter;
    if (!g_dialog.error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%s", g_dialog.error.c_str());
    ImGui::TextDisabled("Enter: OK   Escape: cancel");
    const bool ok = ImGui::Button("OK") || enter;
    if (ok && run_dialog(app)) {
      g_dialog.kind = PathDialog::Kind::None;
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel") || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false)) {
      g_dialog.kind = PathDialog::Kind::None;
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
}

// The workflow clone's and edit propagation's own settings, under the tool list.
void clone_and_push_options(App& app) {
  if (app.tools.autocomplete == SuggestionTool::Clone) {
    ImGui::TextWrapped("Drag on the shape: the first drag is the source gesture (red) over the strokes to clone, "
                       "each later drag a target gesture (green) where they go. Shift+drag: a new source. "
                       "Escape clears. (The left button draws gestures while this tool is on.)");
    CloneOptions& o = app.clone.options;
    int orient = o.orientation == CloneOrientation::FollowGesture ? 0 : 1;
    int size = o.size == CloneSize::Keep ? 0 : 1;
    bool changed = false;
    ImGui::TextUnformatted("orientation"); ImGui::SameLine();
    changed |= ImGui::RadioButton("follow gesture", &orient, 0); ImGui::SameLine();
    changed |= ImGui::RadioButton("keep##orient", &orient, 1);
    ImGui::TextUnformatted("size"); ImGui::SameLine();
    changed |= ImGui::RadioButton("keep##size", &size, 0); ImGui::SameLine();
    changed |= ImGui::RadioButton("scale with length", &size, 1);
    if (changed) {
      o.orientation = orient == 0 ? CloneOrientation::FollowGesture : CloneOrientation::Keep;
      o.size = size == 0 ? CloneSize::Keep : CloneSize::ScaleWithLength;
      act([&] { app.request_suggestions(); });
    }
    ImGui::Text("source: %s   target: %s", app.clone.source ? ("frame " + std::to_string(app.clone.source->frame)).c_str() : "none",
                app.clone.target ? ("frame " + std::to_string(app.clone.target->frame)).c_str() : "none");
    if (ImGui::Button("clear gestures (Esc)")) act([&] { app.clear_clone_gestures(); });
  }
  if (app.tools.autocomplete == SuggestionTool::Propagation) {
    PushSettings& p = app.push;
    int mode = p.push ? 1 : 0;
    bool changed = ImGui::RadioButton("pull previous frame", &mode, 0);
    ImGui::SameLine();
    changed |= ImGui::RadioButton("push", &mode, 1);
    p.push = mode == 1;
    if (p.push) {
      ImGui::TextUnformatted("to frames");
      const auto& frames = app.doc().structure().frames;
      const int here = app.doc().current_frame();
      for (std::size_t i = 0; i < frames.size(); ++i) {
        if (static_cast<int>(i) == here) continue;
        const int index = frames[i].index;
        auto it = std::find(p.frames.begin(), p.frames.end(), index);
        bool on = it != p.frames.end();
        ImGui::SameLine();
        if (ImGui::Checkbox(("##push" + std::to_string(index)).c_str(), &on)) {
          if (on) p.frames.push_back(index);
          else p.frames.erase(it);
          changed = true;
        }
        ImGui::SameLine(0, 2);
        ImGui::Text("%d", index);
      }
      if (ImGui::Button("all")) {
        p.frames.clear();
        for (std::size_t i = 0; i < frames.size(); ++i)
          if (static_cast<int>(i) != here) p.frames.push_back(frames[i].index);
        changed = true;
      }
      ImGui::SameLine();
      if (ImGui::Button("none")) {
        p.frames.clear();
        changed = true;
      }
      changed |= ImGui::Checkbox("within this frame", &p.within);
      disabled_note("also along the strokes similar to the one the new details lie along");
      changed |= ImGui::SliderInt("last strokes", &p.last, 0, 20, p.last == 0 ? "auto" : "%d");
      disabled_note("push only this frame's last N strokes; auto: those each frame lacks (within: the last brush's run)");
      for (const auto& [index, n] : app.pushed_counts()) ImGui::BulletText("frame %d: %zu strokes", index, n);
    }
    if (changed) act([&] { app.request_suggestions(); });
  }
}

void tools_panel(App& app) {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(8, 28), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(290, io.DisplaySize.y - 28 - kTimelineHeight - 16), ImGuiCond_FirstUseEver);
  ImGui::Begin("Tools");
  ImGui::PushItemWidth(150);
  ToolSettings& t = app.tools;
  int pointer = static_cast<int>(t.pointer);
  ImGui::TextUnformatted("Left button");
  ImGui::RadioButton("brush", &pointer, 0); ImGui::SameLine();
  ImGui::RadioButton("select hints", &pointer, 1);
  ImGui::RadioButton("move", &pointer, 2); ImGui::SameLine();
  ImGui::RadioButton("rotate", &pointer, 3); ImGui::SameLine();
  ImGui::RadioButton("scale", &pointer, 4);
  t.pointer = static_cast<PointerTool>(pointer);

  if (ImGui::CollapsingHeader("Brush", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (ImGui::BeginCombo("brush", std::string(to_string(t.brush)).c_str())) {
      for (int b = 0; b < kBrushTypeCount; ++b) {
        const BrushType bt = static_cast<BrushType>(b);
        if (ImGui::Selectable(std::string(to_string(bt)).c_str(), bt == t.brush)) t.brush = bt;
      }
      ImGui::EndCombo();
    }
    float radius = static_cast<float>(t.radius), strength = static_cast<float>(t.strength);
    ImGui::SliderFloat("radius", &radius, 0.005f, 0.3f, "%.3f x size");
    ImGui::SliderFloat("strength", &strength, 0.0f, 1.0f);
    t.radius = radius;
    t.strength = strength;
    float gamma = static_cast<float>(app.tablet.curve.gamma), lo = static_cast<float>(app.tablet.curve.min_pressure);
    ImGui::SliderFloat("pressure curve", &gamma, 0.2f, 4.0f, "gamma %.2f");
    ImGui::SliderFloat("min pressure", &lo, 0.0f, 1.0f);
    app.tablet.curve.gamma = gamma;
    app.tablet.curve.min_pressure = lo;
    ImGui::Text("pressure %.2f (%s)", app.tablet.pressure(),
                app.tablet.pen_active() ? "pen" : app.tablets() ? "mouse; tablet found" : "mouse; no tablet");
    bool x = t.symmetry & 1, y = t.symmetry & 2, z = t.symmetry & 4;
    ImGui::TextUnformatted("symmetry"); ImGui::SameLine();
    ImGui::Checkbox("X", &x); ImGui::SameLine();
    ImGui::Checkbox("Y", &y); ImGui::SameLine();
    ImGui::Checkbox("Z", &z);
    t.symmetry = static_cast<uint8_t>((x ? 1 : 0) | (y ? 2 : 0) | (z ? 4 : 0));
    const DyntopoOptions& d = app.doc().options().dyntopo;
    ImGui::BeginDisabled();
    bool dyn = d.enabled;
    ImGui::Checkbox("dynamic topology", &dyn);
    ImGui::EndDisabled();
    disabled_note("always on: the session format stores no engine settings");
    // Applied when the slider is let go: every frame is rebuilt with the new detail.
    static float detail = -1;
    if (!ImGui::IsAnyItemActive() || detail < 0) detail = static_cast<float>(d.detail);
    ImGui::SliderFloat("detail", &detail, 0.05f, 1.0f, "%.2f x radius", ImGuiSliderFlags_Logarithmic);
    if (ImGui::IsItemDeactivatedAfterEdit()) act([&] { app.set_dyntopo_detail(detail); });
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("The longest edge a stroke leaves, relative to the brush radius (smaller: denser). Kept in "
                        "SESSION.viewer.json; changing it re-sculpts every frame with it and clears undo.");
  }

  if (ImGui::CollapsingHeader("Autocomplete", ImGuiTreeNodeFlags_DefaultOpen)) {
    static const std::pair<const char*, SuggestionTool> tools[] = {
        {"brush hint across frames", SuggestionTool::BrushHintAcross}, {"brush hint within a frame", SuggestionTool::BrushHintWithin},
        {"manipulation hint", SuggestionTool::ManipulationHint},      {"edit propagation", SuggestionTool::Propagation},
        {"workflow clone", SuggestionTool::Clone},                     {"interpolation", SuggestionTool::Interpolation}};
    if (ImGui::RadioButton("off", !t.autocomplete)) act([&] { app.set_autocomplete(std::nullopt); });
    for (const auto& [name, tool] : tools) {
      const bool available = tool == SuggestionTool::BrushHintAcross || tool == SuggestionTool::BrushHintWithin || tool == SuggestionTool::ManipulationHint ||
                             tool == SuggestionTool::Interpolation || tool == SuggestionTool::Propagation || tool == SuggestionTool::Clone;
      if (!available) ImGui::BeginDisabled();
      if (ImGui::RadioButton(name, t.autocomplete == tool)) act([&] { app.set_autocomplete(tool); });
      if (!available) {
        ImGui::EndDisabled();
        disabled_note("not in this build yet");
      }
    }
    clone_and_push_options(app);
    ImGui::TextWrapped("%s%s", app.suggestion_status().c_str(), app.suggestions_busy() ? " (working)" : "");
    if (ImGui::Button("accept all (A)")) act([&] { app.accept_all(); });
    ImGui::SameLine();
    if (ImGui::Button("next alternative (Tab)")) act([&] { app.next_alternative(true); });
    ImGui::TextWrapped("Brush on to ignore; the select-hints brush accepts the hints it passes over.");
  }
  ImGui::PopItemWidth();
  ImGui::End();
}

// The in-betweens the interpolation tool would add, before A: ghost frames on
// the timeline (light purple, in brackets); clicking one previews it alone on
// the canvas, clicking it again shows all of them.
void inbetween_ghost_buttons(App& app) {
  const int n = app.inbetween_preview_count();
  for (int k = 0; k < n; ++k) {
    ImGui::SameLine();
    const bool shown = app.inbetween_preview() == k;
    ImGui::PushStyleColor(ImGuiCol_Button, shown ? ImVec4(0.62f, 0.5f, 0.8f, 1) : ImVec4(0.62f, 0.5f, 0.8f, 0.35f));
    const std::string label = "(" + std::to_string(app.inbetween_preview_index(k)) + ")##inbetween" + std::to_string(k);
    if (ImGui::Button(label.c_str())) app.set_inbetween_preview(shown ? -1 : k);
    ImGui::PopStyleColor();
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("in-between preview: A adds it (and the others) as a frame");
  }
}

void timeline_panel(App& app) {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(8, io.DisplaySize.y - kTimelineHeight - 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(io.DisplaySize.x - 16, kTimelineHeight), ImGuiCond_FirstUseEver);
  ImGui::Begin("Timeline");
  const auto& frames = app.doc().structure().frames;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (i) ImGui::SameLine();
    const bool current = static_cast<int>(i) == app.doc().current_frame();
    bool interpolated = !frames[i].operations.empty();
    for (const Operation& op : frames[i].operations)
      interpolated &= std::visit([](const auto& o) { return o.origin == StrokeOrigin::Interpolation; }, op);
    if (current) ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.85f, 0.55f, 0.1f, 1));
    else if (interpolated) ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.62f, 0.5f, 0.8f, 1));
    const std::string label = std::to_string(frames[i].index);
    if (ImGui::Button(label.c_str())) {
      act([&] { app.go_to_frame(frames[i].index); });
    }
    if (current || interpolated) ImGui::PopStyleColor();
    // The in-betweens' ghosts right after the frame they are made from.
    if (app.inbetween_preview_count() > 0 && app.inbetween_preview_index(0) > frames[i].index &&
        (i + 1 == frames.size() || app.inbetween_preview_index(0) < frames[i + 1].index))
      inbetween_ghost_buttons(app);
  }
  static int new_index = -1;
  if (new_index < 0 || app.doc().structure().find_frame(new_index) >= 0) new_index = app.next_free_index();
  ImGui::SetNextItemWidth(90);
  ImGui::InputInt("new frame index", &new_index);
  ImGui::SameLine();
  if (ImGui::Button("add from base")) {
    act([&] { app.add_frame("base", new_index, -1); });
  }
  ImGui::SameLine();
  if (ImGui::Button("add copy")) {
    act([&] { app.add_frame("copy", new_index, -1); });
  }
  ImGui::SameLine();
  if (ImGui::Button("add from manipulation hint")) {
    act([&] { app.add_frame("manipulation", new_index, -1); });
  }

  ImGui::Checkbox("play", &app.timeline.playing);
  ImGui::SameLine();
  float fps = static_cast<float>(app.timeline.fps);
  ImGui::SetNextItemWidth(120);
  ImGui::SliderFloat("fps", &fps, 1.0f, 60.0f, "%.0f");
  app.timeline.fps = fps;
  ImGui::SameLine();
  ImGui::SetNextItemWidth(120);
  if (ImGui::SliderInt("in-betweens", &app.tools.inbetweens, 0, 12)) act([&] { app.request_suggestions(); });
  disabled_note("interpolated frames between this keyframe and the next (the interpolation tool; A adds them)");
  ImGui::SameLine();
  ImGui::Checkbox("onion skin", &app.timeline.onion);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  ImGui::SliderInt("frames", &app.timeline.onion_count, 1, 5);
  ImGui::SameLine();
  ImGui::Checkbox("wireframe", &app.timeline.wireframe);

  const UploadStats* u = app.current_upload_stats();
  if (!g_error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%s", g_error.c_str());
  ImGui::Text("%s%s | GPU upload %zu bytes in %d ranges%s", app.unsaved() ? "* " : "", app.status().c_str(),
              u ? u->bytes : 0, u ? u->ranges : 0, u && u->full ? " (full)" : "");
  ImGui::End();
}

void recovery_dialog(App& app) {
  if (!app.recovery_pending()) return;
  ImGui::OpenPopup("Recover unfinished session");
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x * 0.5f, io.DisplaySize.y * 0.5f), ImGuiCond_Appearing,
                          ImVec2(0.5f, 0.5f));
  if (ImGui::BeginPopupModal("Recover unfinished session", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::PushTextWrapPos(480);
    ImGui::TextUnformatted(app.recovery_text().c_str());
    ImGui::PopTextWrapPos();
    ImGui::TextDisabled("Enter: recover");
    const bool enter = ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Enter), false);
    if (ImGui::Button("Recover") || enter) {
      act([&] { app.recover(true); });
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Discard")) {
      act([&] { app.recover(false); });
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
}

}  // namespace

void draw_ui(App& app) {
  dialog_shortcuts(app);
  menu_bar(app);
  tools_panel(app);
  timeline_panel(app);
  path_dialog(app);
  recovery_dialog(app);
}

}  // namespace autosculpt::viewer
