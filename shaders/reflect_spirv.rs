//! The shader interface (descriptor bindings, push-constant block, vertex inputs) read from
//! SPIR-V words with `rspirv`, for the stages naga cannot read (tessellation), in the same
//! terms as naga's reflection so that both print the same `Reflection` literal. build.rs also
//! runs it on glslang's words of every shader naga reads and checks the two agree, so this
//! reader is tested on every build.

use std::collections::{BTreeMap, HashMap};

use rspirv::dr::{Instruction, Operand};
use rspirv::spirv::{Decoration, Dim, ExecutionModel, Op, StorageClass};

/// One module's interface. The strings are the Rust expressions `src/gpu/shader.rs` defines:
/// a `BindingKind` and an `AttribFormat` variant name.
#[derive(Debug, Default)]
pub struct Interface {
    /// (set, binding) to (variable name, `BindingKind` expression).
    pub bindings: BTreeMap<(u32, u32), (String, String)>,
    /// Bytes of the push-constant block; 0 when there is none.
    pub push_constant_size: u32,
    /// Vertex-stage inputs: (location, name, `AttribFormat` variant), by location.
    pub vertex_inputs: Vec<(u32, String, String)>,
}

impl Interface {
    /// The `Reflection { .. }` literal embedded in the shader table.
    pub fn literal(&self) -> String {
        let bindings: Vec<String> = self
            .bindings
            .iter()
            .map(|((set, binding), (name, kind))| {
                format!("Binding {{ set: {set}, binding: {binding}, name: {name:?}, kind: {kind} }}")
            })
            .collect();
        let inputs: Vec<String> = self
            .vertex_inputs
            .iter()
            .map(|(location, name, format)| {
                format!("VertexInput {{ location: {location}, name: {name:?}, format: AttribFormat::{format} }}")
            })
            .collect();
        format!(
            "Reflection {{ bindings: &[{}], push_constant_size: {}, vertex_inputs: &[{}] }}",
            bindings.join(", "),
            self.push_constant_size,
            inputs.join(", ")
        )
    }

    /// Differences from `other` (naga's reflection of the same source) that the runtime would
    /// notice: a binding this side has that `other` lacks or types differently, another
    /// push-constant size, other vertex inputs. `other` may have more bindings: naga keeps
    /// declarations the shader never uses, glslang drops some.
    pub fn disagreements(&self, other: &Interface) -> Vec<String> {
        let mut out = Vec::new();
        for (key, (name, kind)) in &self.bindings {
            match other.bindings.get(key) {
                Some((_, k)) if k == kind => {}
                Some((_, k)) => out.push(format!("set {} binding {} (`{name}`): {kind} here, {k} in naga", key.0, key.1)),
                None => out.push(format!("set {} binding {} (`{name}`) is missing from naga's reflection", key.0, key.1)),
            }
        }
        let (a, b) = (self.push_constant_size, other.push_constant_size);
        if a != 0 && b != 0 && a != b {
            out.push(format!("push constants: {a} bytes here, {b} in naga"));
        }
        let key = |v: &[(u32, String, String)]| v.iter().map(|(l, _, f)| (*l, f.clone())).collect::<Vec<_>>();
        if key(&self.vertex_inputs) != key(&other.vertex_inputs) {
            out.push(format!("vertex inputs: {:?} here, {:?} in naga", self.vertex_inputs, other.vertex_inputs));
        }
        out
    }
}

/// What the module's instructions say about each id.
#[derive(Default)]
struct Ids<'m> {
    names: HashMap<u32, String>,
    decorations: HashMap<(u32, Decoration), u32>,
    member_offsets: HashMap<(u32, u32), u32>,
    matrix_strides: HashMap<(u32, u32), u32>,
    defs: HashMap<u32, &'m Instruction>,
}

fn literal(op: Option<&Operand>) -> Option<u32> {
    match op {
        Some(Operand::LiteralBit32(v)) => Some(*v),
        _ => None,
    }
}

fn id(op: Option<&Operand>) -> Option<u32> {
    match op {
        Some(Operand::IdRef(v)) => Some(*v),
        _ => None,
    }
}

/// Reads the interface of the module's single entry point from `words`.
pub fn reflect(words: &[u32]) -> Result<Interface, String> {
    let module = rspirv::dr::load_words(words).map_err(|e| format!("parsing SPIR-V: {e}"))?;
    let mut ids = Ids::default();
    for inst in &module.debug_names {
        if inst.class.opcode == Op::Name {
            if let (Some(target), Some(Operand::LiteralString(name))) = (id(inst.operands.first()), inst.operands.get(1)) {
                ids.names.insert(target, name.clone());
            }
        }
    }
    for inst in &module.annotations {
        let ops = &inst.operands;
        match (inst.class.opcode, id(ops.first())) {
            (Op::Decorate, Some(target)) => {
                if let Some(Operand::Decoration(d)) = ops.get(1) {
                    // Flags (Block) carry no literal; record them as present.
                    ids.decorations.insert((target, *d), literal(ops.get(2)).unwrap_or(0));
                }
            }
            (Op::MemberDecorate, Some(target)) => {
                let member = literal(ops.get(1)).unwrap_or(u32::MAX);
                match (ops.get(2), literal(ops.get(3))) {
                    (Some(Operand::Decoration(Decoration::Offset)), Some(v)) => {
                        ids.member_offsets.insert((target, member), v);
                    }
                    (Some(Operand::Decoration(Decoration::MatrixStride)), Some(v)) => {
                        ids.matrix_strides.insert((target, member), v);
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
    for inst in &module.types_global_values {
        if let Some(rid) = inst.result_id {
            ids.defs.insert(rid, inst);
        }
    }
    let vertex = match module.entry_points.as_slice() {
        [ep] => matches!(ep.operands.first(), Some(Operand::ExecutionModel(ExecutionModel::Vertex))),
        eps => return Err(format!("expected one entry point, found {}", eps.len())),
    };

    let mut out = Interface::default();
    for var in module.types_global_values.iter().filter(|i| i.class.opcode == Op::Variable) {
        let (Some(vid), Some(Operand::StorageClass(class))) = (var.result_id, var.operands.first()) else { continue };
        let name = ids.names.get(&vid).cloned().unwrap_or_default();
        let pointee = var.result_type.and_then(|t| ids.defs.get(&t)).and_then(|p| id(p.operands.get(1)));
        let pointee = pointee.ok_or_else(|| format!("variable `{name}` has no pointer type"))?;
        let kind = match class {
            StorageClass::PushConstant => {
                out.push_constant_size = ids.size_of(pointee, false)?;
                continue;
            }
            StorageClass::Input if vertex => {
                if ids.decorations.contains_key(&(vid, Decoration::BuiltIn)) {
                    continue;
                }
                let Some(&location) = ids.decorations.get(&(vid, Decoration::Location)) else { continue };
                out.vertex_inputs.push((location, name, ids.attrib_format(pointee)));
                continue;
            }
            StorageClass::Uniform | StorageClass::UniformConstant | StorageClass::StorageBuffer => {
                ids.binding_kind(pointee, *class, &name)?
            }
            _ => continue,
        };
        let set = ids.decorations.get(&(vid, Decoration::DescriptorSet));
        let binding = ids.decorations.get(&(vid, Decoration::Binding));
        let (Some(&set), Some(&binding)) = (set, binding) else {
            return Err(format!("resource `{name}` has no set or binding"));
        };
        out.bindings.insert((set, binding), (name, kind));
    }
    out.vertex_inputs.sort();
    Ok(out)
}

impl Ids<'_> {
    fn def(&self, ty: u32) -> Result<&Instruction, String> {
        self.defs.get(&ty).copied().ok_or_else(|| format!("type %{ty} is not defined"))
    }

    /// The `BindingKind` of a resource of type `ty` in `class`.
    fn binding_kind(&self, ty: u32, class: StorageClass, name: &str) -> Result<String, String> {
        let def = self.def(ty)?;
        Ok(match (def.class.opcode, class) {
            (Op::TypeStruct, StorageClass::Uniform) if self.decorations.contains_key(&(ty, Decoration::BufferBlock)) => {
                "BindingKind::StorageBuffer".into()
            }
            (Op::TypeStruct, StorageClass::Uniform) => {
                format!("BindingKind::UniformBuffer {{ size: {} }}", self.size_of(ty, true)?)
            }
            (Op::TypeStruct, StorageClass::StorageBuffer) => "BindingKind::StorageBuffer".into(),
            (Op::TypeSampler, _) => "BindingKind::Sampler".into(),
            (Op::TypeImage, _) => {
                let ops = &def.operands;
                let arrayed = literal(ops.get(3)) == Some(1);
                let dim = match (ops.get(1), arrayed) {
                    (Some(Operand::Dim(Dim::Dim1D)), _) => "D1",
                    (Some(Operand::Dim(Dim::Dim2D)), false) => "D2",
                    (Some(Operand::Dim(Dim::Dim2D)), true) => "D2Array",
                    (Some(Operand::Dim(Dim::Dim3D)), _) => "D3",
                    (Some(Operand::Dim(Dim::DimCube)), _) => "Cube",
                    (d, _) => return Err(format!("resource `{name}`: image dimension {d:?} has no ImageDim")),
                };
                // Operand 5 is Sampled: 1 sampled, 2 storage.
                match literal(ops.get(5)) {
                    Some(2) => format!("BindingKind::StorageImage(ImageDim::{dim})"),
                    _ => format!("BindingKind::SampledImage(ImageDim::{dim})"),
                }
            }
            // The runtime makes one descriptor per binding, as naga's reflection assumes.
            (Op::TypeArray | Op::TypeRuntimeArray, _) => {
                return Err(format!("resource `{name}` is an array of descriptors, which the runtime layout cannot describe"))
            }
            (Op::TypeSampledImage, _) => {
                return Err(format!("resource `{name}` is a combined image sampler; declare a texture and a sampler"))
            }
            (op, _) => return Err(format!("resource `{name}` has unsupported type {op:?}")),
        })
    }

    /// `AttribFormat` variant name of a vertex input of type `ty`, as naga names its kind.
    fn attrib_format(&self, ty: u32) -> String {
        let scalar = |t: u32| -> Option<&'static str> {
            let d = self.defs.get(&t)?;
            match d.class.opcode {
                Op::TypeFloat if literal(d.operands.first()) == Some(32) => Some("Float"),
                Op::TypeInt if literal(d.operands.first()) == Some(32) => {
                    Some(if literal(d.operands.get(1)) == Some(1) { "Sint" } else { "Uint" })
                }
                _ => None,
            }
        };
        let format = match self.defs.get(&ty).map(|d| (d.class.opcode, *d)) {
            Some((Op::TypeVector, d)) => {
                id(d.operands.first()).and_then(scalar).zip(literal(d.operands.get(1))).map(|(s, n)| format!("{s}{n}"))
            }
            Some(_) => scalar(ty).map(|s| format!("{s}1")),
            None => None,
        };
        format.unwrap_or_else(|| "Unknown".into())
    }

    /// (size, alignment) in bytes of `ty` as laid out by its decorations. `std140` rounds struct
    /// and array alignment up to 16, as uniform blocks do.
    fn layout(&self, ty: u32, std140: bool) -> Result<(u32, u32), String> {
        let def = self.def(ty)?;
        let ops = &def.operands;
        let round16 = |a: u32| if std140 { a.max(16) } else { a };
        Ok(match def.class.opcode {
            Op::TypeFloat | Op::TypeInt => {
                let bytes = literal(ops.first()).unwrap_or(32) / 8;
                (bytes, bytes)
            }
            Op::TypeBool => (4, 4),
            Op::TypeVector => {
                let (s, _) = self.layout(id(ops.first()).ok_or("vector without component")?, std140)?;
                let n = literal(ops.get(1)).unwrap_or(4);
                (s * n, s * if n == 3 { 4 } else { n })
            }
            // Column-major with the rules' own stride; a struct member's MatrixStride, where
            // given, wins (see `size_of_member`).
            Op::TypeMatrix => {
                let (_, col_align) = self.layout(id(ops.first()).ok_or("matrix without column type")?, std140)?;
                let stride = round16(col_align);
                (literal(ops.get(1)).unwrap_or(4) * stride, stride)
            }
            Op::TypeArray => {
                let elem = id(ops.first()).ok_or("array without element type")?;
                let len = id(ops.get(1)).and_then(|c| self.defs.get(&c)).and_then(|c| literal(c.operands.first()));
                let len = len.ok_or("array length is not a literal constant")?;
                let stride = self.decorations.get(&(ty, Decoration::ArrayStride)).copied();
                let (elem_size, elem_align) = self.layout(elem, std140)?;
                (len * stride.unwrap_or(elem_size), round16(elem_align))
            }
            Op::TypeRuntimeArray => (0, round16(self.layout(id(ops.first()).ok_or("runtime array")?, std140)?.1)),
            Op::TypeStruct => {
                let (mut end, mut align) = (0u32, 1u32);
                for (i, member) in ops.iter().enumerate() {
                    let member = id(Some(member)).ok_or("struct member is not a type")?;
                    let offset = self.member_offsets.get(&(ty, i as u32)).copied().ok_or("struct member has no Offset")?;
                    let (size, a) = self.size_of_member(ty, i as u32, member, std140)?;
                    end = end.max(offset + size);
                    align = align.max(a);
                }
                let align = round16(align);
                (end.div_ceil(align) * align, align)
            }
            op => return Err(format!("cannot lay out a {op:?}")),
        })
    }

    fn size_of_member(&self, strukt: u32, index: u32, ty: u32, std140: bool) -> Result<(u32, u32), String> {
        let (size, align) = self.layout(ty, std140)?;
        let def = self.def(ty)?;
        match (def.class.opcode, self.matrix_strides.get(&(strukt, index))) {
            (Op::TypeMatrix, Some(&stride)) => Ok((literal(def.operands.get(1)).unwrap_or(4) * stride, align)),
            _ => Ok((size, align)),
        }
    }

    /// The size of a block of struct type `ty`.
    fn size_of(&self, ty: u32, std140: bool) -> Result<u32, String> {
        Ok(self.layout(ty, std140)?.0)
    }
}
