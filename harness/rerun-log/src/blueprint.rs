//! A default blueprint written entity by entity, as the SDK's own
//! `Blueprint` does, because the Rust SDK 0.36.3 sets no view properties on
//! 3D, time-series or text-log views (only the Python SDK does): the 3D views'
//! camera (`EyeControls3D`), the `eta` plot's x range (`TimeAxis`), y range
//! (`ScalarAxis`) and legend corner (`PlotLegend`), the verdict log's columns
//! (`TextLogColumns`). The layout is the same kind of tree of containers and
//! views; ids are derived from the names, so a blueprint is the same for the
//! same run.

use rerun::blueprint::components::{
    ActiveTab, ColumnShare, ContainerKind, IncludedContent, PanelState, QueryExpression, RootContainer, RowShare,
    ViewClass,
};
use rerun::external::re_log_types::BlueprintActivationCommand;
use rerun::external::re_sdk_types::blueprint::archetypes as bp;
use rerun::{AsComponents, RecordingStream, RecordingStreamBuilder, SerializedComponentBatch};

use crate::{RerunError, APPLICATION_ID};

/// One node of the layout: a container or a view.
pub(crate) enum Node {
    /// A container of `kind` with children and their shares (columns of a horizontal
    /// container, rows of a vertical one).
    Container { kind: ContainerKind, name: String, children: Vec<Node>, shares: Vec<f32> },
    /// A view.
    View(View),
}

/// A view: its class (`3D`, `TimeSeries`, `TextLog`, `TextDocument`), name, origin, contents
/// and properties (`view/<id>/<Archetype>` entities).
pub(crate) struct View {
    pub class: &'static str,
    pub name: String,
    pub origin: String,
    pub contents: Vec<String>,
    pub properties: Vec<(&'static str, Vec<SerializedComponentBatch>)>,
}

impl View {
    pub fn new(class: &'static str, name: impl Into<String>, origin: impl Into<String>) -> View {
        View {
            class,
            name: name.into(),
            origin: origin.into(),
            contents: vec!["$origin/**".into()],
            properties: Vec::new(),
        }
    }

    pub fn with_contents(mut self, contents: impl IntoIterator<Item = impl Into<String>>) -> View {
        self.contents = contents.into_iter().map(Into::into).collect();
        self
    }

    /// A view property: an archetype logged at `view/<id>/<name>` (`name` is the archetype's).
    pub fn with_property(mut self, name: &'static str, archetype: &dyn AsComponents) -> View {
        self.properties.push((name, archetype.as_serialized_batches()));
        self
    }
}

impl Node {
    pub fn container(kind: ContainerKind, name: impl Into<String>, children: Vec<Node>, shares: Vec<f32>) -> Node {
        Node::Container { kind, name: name.into(), children, shares }
    }
}

/// The whole blueprint: the layout and the panels.
pub(crate) struct Layout {
    pub root: Node,
    /// The blueprint (left) panel's state.
    pub blueprint_panel: PanelState,
    /// The selection (right) panel's state.
    pub selection_panel: PanelState,
    /// The time panel.
    pub time_panel: bp::TimePanelBlueprint,
}

/// A UUID from a name (FNV-1a, two seeds; version 4 and variant bits set): the viewer parses
/// view and container ids from their entity paths as UUIDs.
fn id_of(name: &str) -> [u8; 16] {
    let fnv = |seed: u64| name.bytes().fold(seed, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3));
    let mut bytes = [0u8; 16];
    bytes[..8].copy_from_slice(&fnv(0xcbf2_9ce4_8422_2325).to_be_bytes());
    bytes[8..].copy_from_slice(&fnv(0x8422_2325_cbf2_9ce4).to_be_bytes());
    bytes[6] = (bytes[6] & 0x0f) | 0x40;
    bytes[8] = (bytes[8] & 0x3f) | 0x80;
    bytes
}

fn uuid_text(b: &[u8; 16]) -> String {
    let hex: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!("{}-{}-{}-{}-{}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
}

/// Logs a node and its children; returns its entity path and id.
fn log_node(rec: &RecordingStream, node: &Node, path: &str) -> Result<(String, [u8; 16]), RerunError> {
    let id = id_of(path);
    match node {
        Node::View(v) => {
            let entity = format!("view/{}", uuid_text(&id));
            let contents = bp::ViewContents::new(v.contents.iter().map(|q| QueryExpression(q.clone().into())));
            rec.log(format!("{entity}/ViewContents"), &contents)?;
            rec.log(
                entity.clone(),
                &bp::ViewBlueprint::new(ViewClass(v.class.into()))
                    .with_display_name(v.name.clone())
                    .with_space_origin(v.origin.clone()),
            )?;
            for (name, batches) in &v.properties {
                rec.log_serialized_batches(format!("{entity}/{name}"), false, batches.iter().cloned())?;
            }
            Ok((entity, id))
        }
        Node::Container { kind, name, children, shares } => {
            let entity = format!("container/{}", uuid_text(&id));
            let mut included = Vec::new();
            for (i, child) in children.iter().enumerate() {
                included.push(log_node(rec, child, &format!("{path}/{i}"))?.0);
            }
            let mut arch = bp::ContainerBlueprint::new(*kind)
                .with_display_name(name.clone())
                .with_contents(included.iter().map(|p| IncludedContent(p.clone().into())));
            if !shares.is_empty() {
                match kind {
                    ContainerKind::Horizontal => {
                        arch = arch.with_col_shares(shares.iter().map(|&s| ColumnShare(s.into())));
                    }
                    ContainerKind::Vertical => {
                        arch = arch.with_row_shares(shares.iter().map(|&s| RowShare(s.into())));
                    }
                    _ => {}
                }
            }
            if *kind == ContainerKind::Tabs {
                if let Some(first) = included.first() {
                    arch = arch.with_active_tab(ActiveTab(first.as_str().into()));
                }
            }
            rec.log(entity.clone(), &arch)?;
            Ok((entity, id))
        }
    }
}

/// Sends the layout to `rec`, active and default: the viewer shows it when the file is opened
/// (as default only, it lost a race with the viewer's own heuristic layout, which is made while
/// the file loads) and brings it back on "reset blueprint".
pub(crate) fn send(rec: &RecordingStream, layout: &Layout, name: &str) -> Result<(), RerunError> {
    let (bp_rec, storage) = RecordingStreamBuilder::new(APPLICATION_ID).blueprint().memory()?;
    // the viewer reads blueprint entities on this timeline
    bp_rec.set_time_sequence("blueprint", 0);
    let (_, root) = log_node(&bp_rec, &layout.root, name)?;
    bp_rec.log(
        "viewport",
        &bp::ViewportBlueprint::new()
            .with_root_container(RootContainer(rerun::datatypes::Uuid { bytes: root }))
            .with_auto_layout(false)
            .with_auto_views(false),
    )?;
    bp_rec.log("blueprint_panel", &bp::PanelBlueprint::new().with_state(layout.blueprint_panel))?;
    bp_rec.log("selection_panel", &bp::PanelBlueprint::new().with_state(layout.selection_panel))?;
    bp_rec.log("time_panel", &layout.time_panel)?;
    bp_rec.flush_blocking().map_err(|e| RerunError::Flush { path: "blueprint".into(), message: e.to_string() })?;
    let msgs = storage.take();
    let Some(blueprint_id) = msgs.first().map(|m| m.store_id().clone()) else {
        return Err(RerunError::Flush { path: "blueprint".into(), message: "no blueprint messages".into() });
    };
    rec.send_blueprint(msgs, BlueprintActivationCommand { blueprint_id, make_active: true, make_default: true });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_uuids_stable_per_name() {
        let a = uuid_text(&id_of("door_handle/0/1"));
        assert_eq!(a, uuid_text(&id_of("door_handle/0/1")));
        assert_ne!(a, uuid_text(&id_of("door_handle/0/2")));
        assert_eq!(a.len(), 36);
        assert_eq!(a.matches('-').count(), 4);
        assert_eq!(&a[14..15], "4", "version 4: {a}");
    }
}
