//! `#[derive(VariableBlock)]`: the FMU variables of a plain struct. See
//! `fmi_export::vars` for the attribute language and the generated trait.
use proc_macro::TokenStream;
use proc_macro2::{Span, TokenStream as Ts};
use quote::{format_ident, quote};
use syn::{parse_macro_input, Data, DeriveInput, Expr, Fields, LitStr, Type};

/// Derives `fmi_export::VariableBlock` for a struct with named fields.
#[proc_macro_derive(VariableBlock, attributes(fmu))]
pub fn derive_variable_block(input: TokenStream) -> TokenStream {
    let input = parse_macro_input!(input as DeriveInput);
    match expand(&input) {
        Ok(t) => t.into(),
        Err(e) => e.to_compile_error().into(),
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Real,
    Integer,
    Boolean,
    Str,
}

#[derive(Default)]
struct Attrs {
    name: Option<LitStr>,
    unit: Option<LitStr>,
    start: Option<Expr>,
    init: Option<Expr>,
    min: Option<Expr>,
    max: Option<Expr>,
    vr: Option<Expr>,
    causality: Option<LitStr>,
    variability: Option<LitStr>,
    items: Option<Expr>,
    type_name: Option<LitStr>,
    depends: Option<Expr>,
    flatten: bool,
}

fn parse_attrs(attrs: &[syn::Attribute]) -> syn::Result<Attrs> {
    let mut a = Attrs::default();
    for attr in attrs.iter().filter(|a| a.path().is_ident("fmu")) {
        attr.parse_nested_meta(|m| {
            let key = m
                .path
                .get_ident()
                .map(|i| i.to_string())
                .unwrap_or_default();
            match key.as_str() {
                "flatten" => a.flatten = true,
                "name" => a.name = Some(m.value()?.parse()?),
                "unit" => a.unit = Some(m.value()?.parse()?),
                "start" => a.start = Some(m.value()?.parse()?),
                "init" => a.init = Some(m.value()?.parse()?),
                "min" => a.min = Some(m.value()?.parse()?),
                "max" => a.max = Some(m.value()?.parse()?),
                "vr" => a.vr = Some(m.value()?.parse()?),
                "causality" => a.causality = Some(m.value()?.parse()?),
                "variability" => a.variability = Some(m.value()?.parse()?),
                "items" => a.items = Some(m.value()?.parse()?),
                "type_name" => a.type_name = Some(m.value()?.parse()?),
                "depends" => a.depends = Some(m.value()?.parse()?),
                _ => return Err(m.error(format!("unknown fmu attribute '{key}'"))),
            }
            Ok(())
        })?;
    }
    Ok(a)
}

fn doc_of(attrs: &[syn::Attribute]) -> String {
    let mut lines = Vec::new();
    for a in attrs.iter().filter(|a| a.path().is_ident("doc")) {
        if let syn::Meta::NameValue(nv) = &a.meta {
            if let Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Str(s),
                ..
            }) = &nv.value
            {
                lines.push(s.value().trim().to_string());
            }
        }
    }
    lines
        .into_iter()
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

fn causality(s: &LitStr) -> syn::Result<(Ts, &'static str, bool)> {
    // (path, text for errors, settable by the host)
    Ok(match s.value().as_str() {
        "parameter" => (quote!(Parameter), "a parameter", true),
        "calculatedParameter" => (quote!(CalculatedParameter), "a calculated parameter", false),
        "input" => (quote!(Input), "an input", true),
        "output" => (quote!(Output), "an output", false),
        "local" => (quote!(Local), "a local variable", false),
        _ => return Err(syn::Error::new(s.span(), "unknown causality")),
    })
}

fn variability(s: &LitStr) -> syn::Result<Ts> {
    Ok(match s.value().as_str() {
        "constant" => quote!(Constant),
        "fixed" => quote!(Fixed),
        "tunable" => quote!(Tunable),
        "discrete" => quote!(Discrete),
        "continuous" => quote!(Continuous),
        _ => return Err(syn::Error::new(s.span(), "unknown variability")),
    })
}

fn kind_of(ty: &Type) -> Option<Kind> {
    let Type::Path(p) = ty else { return None };
    let id = p.path.segments.last()?.ident.to_string();
    Some(match id.as_str() {
        "f64" => Kind::Real,
        "i32" => Kind::Integer,
        "bool" => Kind::Boolean,
        "String" => Kind::Str,
        _ => return None,
    })
}

fn opt<T: quote::ToTokens>(e: &Option<T>, conv: Ts) -> Ts {
    match e {
        Some(e) => quote!(::core::option::Option::Some((#e) #conv)),
        None => quote!(::core::option::Option::None),
    }
}

fn expand(input: &DeriveInput) -> syn::Result<Ts> {
    let ident = &input.ident;
    let Data::Struct(data) = &input.data else {
        return Err(syn::Error::new_spanned(
            input,
            "VariableBlock needs a struct",
        ));
    };
    let Fields::Named(fields) = &data.fields else {
        return Err(syn::Error::new_spanned(
            input,
            "VariableBlock needs named fields",
        ));
    };
    let sattrs = parse_attrs(&input.attrs)?;
    let def_caus = sattrs
        .causality
        .unwrap_or_else(|| LitStr::new("parameter", Span::call_site()));
    let def_var = sattrs
        .variability
        .unwrap_or_else(|| LitStr::new("fixed", Span::call_site()));
    let def_depends = sattrs.depends.clone();

    let fx = quote!(::fmi_export);
    let mut consts = Vec::new();
    let mut declare = Vec::new();
    let mut starts = Vec::new();
    let mut checks = Vec::new();
    let mut len = quote!(0u32);
    // per kind: get arms, set arms, nested get/set calls
    let mut get: [Vec<Ts>; 4] = Default::default();
    let mut set: [Vec<Ts>; 4] = Default::default();
    let mut nested = Vec::new();
    // every Real output field, for the one-pass finiteness check after each step
    let mut finite: Vec<syn::Ident> = Vec::new();
    // pushes of the flat table's `RealField`s (see `fmi_export::vars::RealTable`)
    let mut real_fields = Vec::new();
    let mut prev: Ts = quote!(0u32);
    for f in &fields.named {
        let fid = f.ident.as_ref().expect("named");
        let a = parse_attrs(&f.attrs)?;
        let cname = format_ident!("{}", fid.to_string().to_uppercase());
        let off = match &a.vr {
            Some(n) => quote!((#n) as u32),
            None => prev.clone(),
        };
        consts.push(quote! {
            #[doc = concat!("Value-reference offset of `", stringify!(#fid), "` from the block's base.")]
            pub const #cname: u32 = #off;
        });
        if a.flatten {
            let ty = &f.ty;
            declare.push(quote!(<#ty as #fx::VariableBlock>::declare(base + Self::#cname, out);));
            starts.push(quote!(#fid: <#ty as #fx::VariableBlock>::start_values()));
            checks.push(quote!(#fx::VariableBlock::check_ranges(&self.#fid)?;));
            real_fields.push(quote! {
                {
                    let mut inner = ::std::vec::Vec::new();
                    <#ty as #fx::VariableBlock>::real_fields(&mut inner);
                    for f in inner {
                        // SAFETY: the offset is offset_of! of the embedded block.
                        out.push(unsafe {
                            f.within::<Self>(Self::#cname, ::core::mem::offset_of!(Self, #fid))
                        });
                    }
                }
            });
            nested.push((fid.clone(), cname.clone(), ty.clone()));
            prev = quote!(Self::#cname + <#ty as #fx::VariableBlock>::LEN);
            len = quote!(#fx::vars::max_u32(#len, Self::#cname + <#ty as #fx::VariableBlock>::LEN));
            continue;
        }
        prev = quote!(Self::#cname + 1);
        len = quote!(#fx::vars::max_u32(#len, Self::#cname + 1));
        let kind = kind_of(&f.ty).ok_or_else(|| {
            syn::Error::new_spanned(
                &f.ty,
                "a variable field must be f64, i32, bool or String (or #[fmu(flatten)] a block)",
            )
        })?;
        let name = a
            .name
            .clone()
            .unwrap_or_else(|| LitStr::new(&fid.to_string(), fid.span()));
        let desc = doc_of(&f.attrs);
        let (caus, caus_text, settable) = causality(a.causality.as_ref().unwrap_or(&def_caus))?;
        let var = variability(a.variability.as_ref().unwrap_or(&def_var))?;
        let unit = a.unit.as_ref().map(|u| u.value()).unwrap_or_default();
        let unit_opt = opt(&a.unit, quote!());
        let depends = opt(&a.depends.clone().or_else(|| def_depends.clone()), quote!());
        let (ty, start_val) = match kind {
            Kind::Real => {
                let (s, mn, mx) = (
                    opt(&a.start, quote!(as f64)),
                    opt(&a.min, quote!(as f64)),
                    opt(&a.max, quote!(as f64)),
                );
                (
                    quote!(#fx::VarType::Real { start: #s, unit: #unit_opt, min: #mn, max: #mx }),
                    a.start.as_ref().map(|e| quote!((#e) as f64)),
                )
            }
            Kind::Integer => {
                if let Some(items) = &a.items {
                    let tn = a.type_name.clone().ok_or_else(|| {
                        syn::Error::new(
                            fid.span(),
                            "a choice (items = ...) needs type_name = \"...\"",
                        )
                    })?;
                    let s = opt(&a.start, quote!(as i32));
                    (
                        quote!(#fx::VarType::Enumeration { type_name: #tn, items: #items, start: #s }),
                        a.start.as_ref().map(|e| quote!((#e) as i32)),
                    )
                } else {
                    let (s, mn, mx) = (
                        opt(&a.start, quote!(as i32)),
                        opt(&a.min, quote!(as i32)),
                        opt(&a.max, quote!(as i32)),
                    );
                    (
                        quote!(#fx::VarType::Integer { start: #s, min: #mn, max: #mx }),
                        a.start.as_ref().map(|e| quote!((#e) as i32)),
                    )
                }
            }
            Kind::Boolean => {
                let s = opt(&a.start, quote!());
                (
                    quote!(#fx::VarType::Boolean { start: #s }),
                    a.start.as_ref().map(|e| quote!(#e)),
                )
            }
            Kind::Str => {
                let s = match &a.start {
                    Some(e) => {
                        quote!(::core::option::Option::Some(::std::string::ToString::to_string(#e)))
                    }
                    None => quote!(::core::option::Option::None),
                };
                (
                    quote!(#fx::VarType::String { start: #s }),
                    a.start
                        .as_ref()
                        .map(|e| quote!(::std::string::ToString::to_string(#e))),
                )
            }
        };
        declare.push(quote! {
            out.push(#fx::Variable {
                name: ::std::string::String::from(#name),
                value_reference: base + Self::#cname,
                causality: #fx::Causality::#caus,
                variability: #fx::Variability::#var,
                ty: #ty,
                description: ::std::string::String::from(#desc),
                initial_dependencies: #depends,
            });
        });
        starts.push(match (start_val, &a.init) {
            (Some(v), _) => quote!(#fid: #v),
            (None, Some(e)) => quote!(#fid: #e),
            (None, None) => quote!(#fid: ::core::default::Default::default()),
        });
        let k = kind as usize;
        if kind == Kind::Real && caus_text == "an output" {
            finite.push(fid.clone());
        }
        if kind == Kind::Real {
            // A Real input's set is the finite-value store of `set_body` below.
            let var_text = a.variability.as_ref().unwrap_or(&def_var).value();
            let input = caus_text == "an input" && var_text != "constant";
            real_fields.push(quote! {
                // SAFETY: offset_of! of this f64 field; an input's set is a plain store.
                out.push(unsafe {
                    #fx::vars::RealField::new(Self::#cname, ::core::mem::offset_of!(Self, #fid), #input)
                });
            });
        }
        // range checks
        let range_check = match kind {
            Kind::Real if a.min.is_some() || a.max.is_some() => {
                let (mn, mx) = (opt(&a.min, quote!(as f64)), opt(&a.max, quote!(as f64)));
                Some(quote!(#fx::vars::check_real(#name, v, #mn, #mx, #unit)))
            }
            Kind::Integer if a.items.is_some() => {
                let items = &a.items;
                Some(quote!(#fx::vars::check_choice(#name, v, #items)))
            }
            Kind::Integer if a.min.is_some() || a.max.is_some() => {
                let (mn, mx) = (opt(&a.min, quote!(as i32)), opt(&a.max, quote!(as i32)));
                Some(quote!(#fx::vars::check_integer(#name, v, #mn, #mx)))
            }
            _ => None,
        };
        if let Some(rc) = &range_check {
            checks.push(quote!({ let v = self.#fid; #rc?; }));
        }
        get[k].push(match kind {
            Kind::Str => {
                quote!(Self::#cname => return ::core::option::Option::Some(self.#fid.as_str()),)
            }
            _ => quote!(Self::#cname => return ::core::option::Option::Some(self.#fid),),
        });
        let assign = match kind {
            Kind::Str => quote!(self.#fid = ::std::string::ToString::to_string(value);),
            _ => quote!(self.#fid = value;),
        };
        // Reals are range-checked at initialization (a host may set parameters one by one
        // through an invalid intermediate); integer codes and counts at once.
        let set_body = if !settable {
            quote!(::core::result::Result::Err(#fx::vars::not_settable(#name, #caus_text)))
        } else if kind == Kind::Integer && range_check.is_some() {
            let rc = range_check.clone().unwrap();
            quote!({ let v = value; #rc.map(|()| { #assign }) })
        } else if kind == Kind::Real {
            quote!({
                if value.is_finite() {
                    #assign
                    ::core::result::Result::Ok(())
                } else {
                    ::core::result::Result::Err(#fx::vars::not_finite(#name, value))
                }
            })
        } else {
            quote!({ #assign ::core::result::Result::Ok(()) })
        };
        set[k].push(quote!(Self::#cname => return ::core::option::Option::Some(#set_body),));
    }

    let kinds = [
        ("get_real", "set_real", quote!(f64), quote!(f64)),
        ("get_integer", "set_integer", quote!(i32), quote!(i32)),
        ("get_boolean", "set_boolean", quote!(bool), quote!(bool)),
        ("get_string", "set_string", quote!(&str), quote!(&str)),
    ];
    let mut methods = Vec::new();
    for (k, (g, s, gty, sty)) in kinds.iter().enumerate() {
        let (g, s) = (format_ident!("{g}"), format_ident!("{s}"));
        let (ga, sa) = (&get[k], &set[k]);
        let ng: Vec<Ts> = nested
            .iter()
            .map(|(f, c, ty)| {
                // Only a block whose range holds vr is asked: a lookup costs one compare
                // per block, not a walk through every nested block (the hot path of
                // fmi2GetReal and of the after-step output check).
                quote! {
                    if vr.wrapping_sub(base + Self::#c) < <#ty as #fx::VariableBlock>::LEN {
                        if let ::core::option::Option::Some(x) = #fx::VariableBlock::#g(&self.#f, base + Self::#c, vr) {
                            return ::core::option::Option::Some(x);
                        }
                    }
                }
            })
            .collect();
        let ns: Vec<Ts> = nested
            .iter()
            .map(|(f, c, ty)| {
                quote! {
                    if vr.wrapping_sub(base + Self::#c) < <#ty as #fx::VariableBlock>::LEN {
                        if let ::core::option::Option::Some(x) = #fx::VariableBlock::#s(&mut self.#f, base + Self::#c, vr, value) {
                            return ::core::option::Option::Some(x);
                        }
                    }
                }
            })
            .collect();
        let gmatch = if ga.is_empty() {
            quote!()
        } else {
            quote!(match vr.wrapping_sub(base) { #(#ga)* _ => {} })
        };
        let smatch = if sa.is_empty() {
            quote!()
        } else {
            quote!(match vr.wrapping_sub(base) { #(#sa)* _ => {} })
        };
        methods.push(quote! {
            #[allow(unused_variables)]
            fn #g(&self, base: u32, vr: u32) -> ::core::option::Option<#gty> {
                #gmatch
                #(#ng)*
                ::core::option::Option::None
            }
            #[allow(unused_variables)]
            fn #s(&mut self, base: u32, vr: u32, value: #sty) -> ::core::option::Option<#fx::ModelResult<()>> {
                #smatch
                #(#ns)*
                ::core::option::Option::None
            }
        });
    }

    let nf: Vec<Ts> = nested
        .iter()
        .map(|(f, _, _)| {
            quote! {
                match #fx::VariableBlock::outputs_finite(&self.#f) {
                    ::core::option::Option::Some(true) => {}
                    other => return other,
                }
            }
        })
        .collect();
    // The block's own Real outputs: when they tile one aligned run of the struct (an
    // output block of f64 fields, checked at compile time from offset_of!), one vector pass
    // over that run; otherwise four interleaved sums of the fields. Either way, the value by
    // value test only when the sum is not finite.
    let n_out = finite.len();
    let own = if finite.is_empty() {
        quote!(::core::option::Option::Some(true))
    } else {
        let lanes: Vec<Ts> = finite
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let l = i % 4;
                quote!(acc[#l] += self.#f;)
            })
            .collect();
        let scalar = quote! {
            let mut acc = [-0.0f64; 4];
            #(#lanes)*
            ::core::option::Option::Some(
                ((acc[0] + acc[2]) + (acc[1] + acc[3])).is_finite()
                    || #fx::vars::each_finite(&[#(self.#finite),*])
            )
        };
        if input.generics.params.is_empty() {
            quote! {
                const RUN: ::core::option::Option<usize> = #fx::vars::contiguous_run(
                    &[#(::core::mem::offset_of!(#ident, #finite)),*],
                    ::core::mem::align_of::<#ident>(),
                );
                if let ::core::option::Option::Some(start) = RUN {
                    // SAFETY: the #n_out f64 output fields tile the aligned bytes
                    // [start, start + 8 * #n_out) of Self (contiguous_run), all initialised.
                    let xs = unsafe {
                        ::core::slice::from_raw_parts(
                            (self as *const Self).cast::<u8>().add(start).cast::<f64>(),
                            #n_out,
                        )
                    };
                    return ::core::option::Option::Some(#fx::vars::all_finite(xs));
                }
                #scalar
            }
        } else {
            scalar
        }
    };
    methods.push(quote! {
        fn outputs_finite(&self) -> ::core::option::Option<bool> {
            #(#nf)*
            #own
        }
    });

    methods.push(quote! {
        fn real_fields(out: &mut ::std::vec::Vec<#fx::vars::RealField<Self>>) {
            #(#real_fields)*
        }
    });
    if input.generics.params.is_empty() {
        // One table per type and process (a static in a generic impl would be shared by
        // every instantiation, so generic blocks keep the default: no table).
        methods.push(quote! {
            fn real_table() -> ::core::option::Option<&'static #fx::vars::RealTable<Self>> {
                static TABLE: ::std::sync::OnceLock<#fx::vars::RealTable<#ident>> =
                    ::std::sync::OnceLock::new();
                ::core::option::Option::Some(TABLE.get_or_init(#fx::vars::RealTable::new))
            }
        });
    }
    let (ig, tg, wc) = input.generics.split_for_impl();
    Ok(quote! {
        impl #ig #ident #tg #wc {
            #(#consts)*
        }
        impl #ig #fx::VariableBlock for #ident #tg #wc {
            const LEN: u32 = #len;
            fn declare(base: u32, out: &mut ::std::vec::Vec<#fx::Variable>) {
                #(#declare)*
            }
            fn start_values() -> Self {
                Self { #(#starts),* }
            }
            fn check_ranges(&self) -> #fx::ModelResult<()> {
                #(#checks)*
                ::core::result::Result::Ok(())
            }
            #(#methods)*
        }
    })
}
