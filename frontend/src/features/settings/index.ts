export { SettingsView } from "./components/settings-view";
export { useColumnTemplates, type ColumnTemplate } from "./api/settings";
