#pragma once
// The Dear ImGui panels of the viewer (the paper's Fig. 3): menu bar, tools
// panel, timeline, status bar and the recovery dialog. They only read the
// App's state and call its actions.
namespace autosculpt::viewer {
class App;
/// Builds this frame's panels (between ImGui::NewFrame and ImGui::Render).
void draw_ui(App& app);
}  // namespace autosculpt::viewer
