# Pictures of the cases, as the paper's Fig. 1 (simulator/analysis/pictures.py): every case's
# snapshot.png, and a gallery of the config's `gallery` cases in the report.


rule case_picture:
    input:
        f"{RESULTS}/cases/{{case}}/status.json",
    output:
        f"{RESULTS}/cases/{{case}}/snapshot.png",
    log:
        f"{RESULTS}/logs/case_picture/{{case}}.log",
    localrule: True
    conda:
        "../envs/simulator.yaml"
    script:
        "../scripts/case_picture.py"


rule gallery_picture:
    input:
        f"{RESULTS}/cases/{{case}}/snapshot.png",
    output:
        report(f"{RESULTS}/report/gallery/{{case}}.png", caption="../report/gallery.rst",
               category="Gallery", subcategory="{case}"),
    log:
        f"{RESULTS}/logs/gallery_picture/{{case}}.log",
    localrule: True
    conda:
        "../envs/simulator.yaml"
    shell:
        "cp {input} {output} 2> {log}"
